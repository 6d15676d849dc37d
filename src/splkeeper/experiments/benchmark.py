"""The joined keeper's benchmark: every keeper on the same fixed, seeded shot sets.

Two shot sets, ``penalty`` and ``open_play`` (the Keeper task's ``keeper_task.scenario``), each
``shots`` episodes of one seeded scene stream: episode e of a set is stream (stream seed, e),
whichever keeper plays it, so every keeper faces the same shots. The stream seed is the
benchmark seed + BENCHMARK_SEED_OFFSET, apart from training (a run of seed S plays streams
(S, s * 2^32 + e)) and from evaluation (seed S + 1000003); a run whose seed is the stream seed is
refused. (In open play a keeper that touches the rolling ball before the kick changes where it
is kicked from, so which shots are on target can differ, rarely, between keepers: each keeper's
save rate is over its own shots on target, the paired figures over those on target for both.)
Keepers: ``learned`` (every seed's agent of a keeper run folder, greedy, each on the
whole shot set), ``paper_fused`` (the paper's two learned behaviours switched by B-Human's
trigger, splkeeper.agents.native.FUSED: per seed a decentralized positioner and a catcher trained
natively for `paper_episodes` on the benchmark's config, its Position and Catch tasks, streams of
the benchmark seed; as many seeds as the learned keeper has, else FUSED_SEEDS) and the core's
hand-coded keepers (splkeeper.agents.native.BASELINES["keeper"]).

Per shot set and keeper (`keeper_figures`): the save rate on shots on target with its 95 %
interval (Wilson for a hand-coded keeper; for the seeded keepers ``learned`` and ``paper_fused``,
where each shot's value is the fraction of the seeds that saved it, the percentile bootstrap over
shots), goals per shot, needless dives and dives per shot, mean time on the ground, and for a
seeded keeper each seed's save rate.
Per shot set, learned minus bhuman on the same shots on target (`paired_comparison`): the
difference with its paired bootstrap interval, McNemar's exact test of bhuman against the
learned keeper's majority vote per shot (saved by more than half of the seeds; a tie is a miss),
and the share of the bhuman-to-oracle gap the learned keeper closes, with its bootstrap interval.

`benchmark` writes benchmark.json, benchmark.md and benchmark.png; the same command gives the
same benchmark.json, bit for bit.
"""

from __future__ import annotations

import math
import os
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any, Mapping, Sequence, TextIO

import numpy as np

from splkeeper import config as config_lib
from splkeeper._files import atomic_path
from splkeeper.agents.native import BASELINES, FUSED, LEARNED, MAX_EPISODE_STEPS, paper_fused_parts, run_native
from splkeeper.experiments import runs
from splkeeper.experiments.compare import gap_closed

TASK = "keeper"
# The shot sets: each is the Keeper task's scenario of that name.
SHOT_SETS = ("penalty", "open_play")
# A benchmark of seed B plays the scene streams of seed B + this offset (documented above).
BENCHMARK_SEED_OFFSET = 2_000_003
DEFAULT_SHOTS = 5000
MAX_SHOTS = 2**24
DEFAULT_RESAMPLES = 10_000
LEARNED_KEEPER = "learned"
# The fused keeper's behaviours train for the paper's episodes, with the learned keeper's seeds
# (without a run: this many).
PAPER_FUSED, PAPER_EPISODES, FUSED_SEEDS = "paper_fused", 1000, 10
# The keeper the learned one is compared with, and the upper bound of the gap.
REFERENCE, UPPER_BOUND = "bhuman", "oracle"
PRESET_WITHOUT_RUN = "nao"
BENCHMARK_JSON, BENCHMARK_MD, BENCHMARK_PNG = "benchmark.json", "benchmark.md", "benchmark.png"
LEVEL = 0.95
# The per-episode metrics the figures are made of (names of the core's EpisodeMetrics<KeeperTask>).
METRICS = ("saved", "goal", "shot_on_target", "dived", "needless_dive", "time_down_s")
# Bootstrap resamples drawn at once: (chunk x shots) indices in memory.
_CHUNK_CELLS = 2**21


def hand_coded_keepers() -> tuple[str, ...]:
    """The core's hand-coded keepers of the Keeper task (new ones join by themselves)."""
    return tuple(BASELINES.get(TASK, ()))


def fused_keepers() -> tuple[str, ...]:
    """The keepers fused from the paper's learned behaviours (trained by the benchmark)."""
    return tuple(FUSED.get(TASK, ()))


def train_paper_fused(
    config: Mapping[str, Mapping[str, Any]], *, seeds: int, seed: int, episodes: int = PAPER_EPISODES, threads: int = 0,
) -> tuple[dict[str, Any], list[np.ndarray]]:
    """The paper's positioner (``sarsa_decentralized``) and catcher (``sarsa``), tuned settings,
    trained natively on `config`'s Position and Catch tasks: paper_fused's settings and weights."""
    positioner = run_native("position", "sarsa_decentralized", config=config, episodes=episodes, seeds=seeds,
                            seed=seed, threads=threads)
    catcher = run_native("catch", "sarsa", config=config, episodes=episodes, seeds=seeds, seed=seed, threads=threads)
    return paper_fused_parts(config, positioner, catcher)


# ---------------------------------------------------------------------------------------
# Statistics (pure functions over arrays)
# ---------------------------------------------------------------------------------------


def _z(level: float) -> float:
    from scipy.special import ndtri

    return float(ndtri(0.5 * (1.0 + level)))


def wilson_interval(successes: int, trials: int, level: float = LEVEL) -> tuple[float, float]:
    """Wilson's score interval of a binomial proportion, e.g. 8 of 10 -> (0.490, 0.943);
    (nan, nan) for no trials."""
    if trials == 0:
        return float("nan"), float("nan")
    if not 0 <= successes <= trials:
        raise ValueError(f"successes = {successes!r} must lie in [0, trials = {trials!r}]")
    z = _z(level)
    p = successes / trials
    denominator = 1.0 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denominator
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denominator
    # Exactly 0 and 1 at the ends (rounding would leave them a hair inside).
    return (0.0 if successes == 0 else centre - half), (1.0 if successes == trials else centre + half)


def mcnemar_exact(first_only: int, second_only: int) -> float:
    """McNemar's exact two-sided p-value from the discordant pairs (saved by the first keeper
    only, by the second only): the binomial test of first_only in first_only + second_only at
    1/2, e.g. (1, 9) -> 22/1024. 1.0 without discordant pairs."""
    from scipy.stats import binomtest

    first_only, second_only = int(first_only), int(second_only)
    if first_only < 0 or second_only < 0:
        raise ValueError(f"discordant counts ({first_only}, {second_only}) must be non-negative")
    if first_only + second_only == 0:
        return 1.0
    return float(binomtest(first_only, first_only + second_only, 0.5).pvalue)


def bootstrap_means(rows: np.ndarray, resamples: int, rng: np.random.Generator) -> np.ndarray:
    """Means of `resamples` resamples (with replacement) of the columns of `rows` (k x n): the
    same resampled columns for every row, so the rows stay paired. Returns k x resamples."""
    rows = np.atleast_2d(np.asarray(rows, dtype=np.float64))
    k, n = rows.shape
    if n == 0:
        return np.full((k, resamples), np.nan)
    out = np.empty((k, resamples))
    chunk = max(1, _CHUNK_CELLS // n)
    for start in range(0, resamples, chunk):
        count = min(chunk, resamples - start)
        index = rng.integers(0, n, size=(count, n))
        for i in range(k):
            out[i, start : start + count] = rows[i][index].mean(axis=1)
    return out


def percentile_interval(values: np.ndarray, level: float = LEVEL) -> tuple[float, float]:
    """The central `level` interval of bootstrap values (non-finite ones left out)."""
    values = np.asarray(values, dtype=np.float64)
    values = values[np.isfinite(values)]
    if values.size == 0:
        return float("nan"), float("nan")
    low, high = np.quantile(values, [0.5 * (1 - level), 0.5 * (1 + level)])
    return float(low), float(high)


def keeper_figures(
    columns: Mapping[str, np.ndarray], *, learned: bool = False, resamples: int = DEFAULT_RESAMPLES,
    rng: np.random.Generator | None = None,
) -> dict[str, Any]:
    """One keeper's figures on one shot set. `columns`: metric name -> (seeds, shots) array, one
    row per agent (a hand-coded keeper has one). Shots on target are those on target in every
    row. `learned` takes the interval from the bootstrap over shots of the rows' mean (`rng`
    draws it), and reports each row's save rate; otherwise Wilson's interval."""
    saved_all = np.asarray(columns["saved"], dtype=np.float64)
    seeds, shots = saved_all.shape
    on_target = np.asarray(columns["shot_on_target"]).astype(bool).all(axis=0)
    saved = saved_all[:, on_target]
    per_shot = saved.mean(axis=0)
    n = int(on_target.sum())
    figures: dict[str, Any] = {
        "save_rate": float(per_shot.mean()) if n else float("nan"),
        "shots": int(shots),
        "shots_on_target": n,
        "goals_per_shot": float(np.mean(columns["goal"])),
        "needless_dive_rate": float(np.mean(columns["needless_dive"])),
        "dive_rate": float(np.mean(columns["dived"])),
        "time_down_s": float(np.mean(columns["time_down_s"])),
        "agents": int(seeds),
    }
    if learned:
        rng = np.random.default_rng(0) if rng is None else rng
        figures["save_rate_ci95"] = list(percentile_interval(bootstrap_means(per_shot, resamples, rng)[0]))
        figures["ci_method"] = f"percentile bootstrap over shots of the mean of {seeds} seeds, {resamples} resamples"
        seed_rates = saved.mean(axis=1) if n else np.full(seeds, np.nan)
        figures["seed_save_rates"] = [float(r) for r in seed_rates]
        figures["seed_save_rate_min"] = float(np.min(seed_rates))
        figures["seed_save_rate_median"] = float(np.median(seed_rates))
        figures["seed_save_rate_max"] = float(np.max(seed_rates))
    else:
        figures["save_rate_ci95"] = list(wilson_interval(int(saved.sum()), n * seeds))
        figures["ci_method"] = "Wilson"
    return figures


def paired_comparison(
    learned: Mapping[str, np.ndarray], reference: Mapping[str, np.ndarray],
    upper_bound: Mapping[str, np.ndarray] | None = None, *, resamples: int = DEFAULT_RESAMPLES,
    rng: np.random.Generator | None = None,
) -> dict[str, Any]:
    """Learned minus the reference keeper on the shots on target for both (and the upper bound),
    each a dict of metric -> (seeds, shots): the difference of save rates (learned: per shot the
    fraction of its seeds that saved it) with its paired bootstrap interval, McNemar's exact test
    of the reference against the learned majority vote, and with `upper_bound` the share of the
    reference-to-upper-bound gap closed, (learned - reference) / (upper - reference)."""
    rng = np.random.default_rng(0) if rng is None else rng
    keepers = [learned, reference] + ([upper_bound] if upper_bound is not None else [])
    on_target = np.logical_and.reduce(
        [np.asarray(k["shot_on_target"]).astype(bool).all(axis=0) for k in keepers])
    rows = np.stack([np.asarray(k["saved"], dtype=np.float64)[:, on_target].mean(axis=0) for k in keepers])
    n = int(on_target.sum())
    means = rows.mean(axis=1) if n else np.full(len(keepers), np.nan)
    draws = bootstrap_means(rows, resamples, rng)
    # Majority vote: saved by more than half of the learned seeds (a tie is a miss).
    vote = rows[0] > 0.5
    reference_saved = rows[1] > 0.5
    learned_only, reference_only = int(np.sum(vote & ~reference_saved)), int(np.sum(~vote & reference_saved))
    out: dict[str, Any] = {
        "difference": float(means[0] - means[1]),
        "difference_ci95": list(percentile_interval(draws[0] - draws[1])),
        "method": f"paired percentile bootstrap over shots, {resamples} resamples",
        "shots_on_target": n,
        "mcnemar": {
            "learned_only": learned_only,
            "reference_only": reference_only,
            "p_value": mcnemar_exact(learned_only, reference_only),
            "learned_vote": "saved by more than half of the seeds",
            # The vote is a keeper of its own: its save rate can differ from the seeds' mean.
            "learned_vote_save_rate": float(vote.mean()) if n else float("nan"),
        },
    }
    if upper_bound is not None:
        with np.errstate(divide="ignore", invalid="ignore"):
            shares = (draws[0] - draws[1]) / (draws[2] - draws[1])
        out["gap_closed"] = gap_closed(float(means[0]), float(means[1]), float(means[2]))
        out["gap_closed_ci95"] = list(percentile_interval(shares))
        out["upper_bound_minus_reference"] = float(means[2] - means[1])
    return out


# ---------------------------------------------------------------------------------------
# Runs
# ---------------------------------------------------------------------------------------


def _check_int(name: str, value: Any, least: int, most: int, flags: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not least <= value <= most:
        label = f"--{name.replace('_', '-')} {value!r}" if flags else f"{name} = {value!r}"
        raise ValueError(f"{label} must be an integer in [{least}, {most}]")
    return int(value)


def _keepers(keepers: Sequence[str] | None, learned: bool, flags: str) -> tuple[str, ...]:
    known = ((LEARNED_KEEPER,) if learned else ()) + fused_keepers() + hand_coded_keepers()
    if keepers is None:
        return known
    if isinstance(keepers, str):
        keepers = [k for k in keepers.split(",") if k.strip()]
    keepers = [k.strip() for k in keepers]
    label = "--keepers" if flags else "keepers"
    if not keepers:
        raise ValueError(f"{label} names no keeper (known: {', '.join(known)})")
    for k in keepers:
        if k == LEARNED_KEEPER and not learned:
            raise ValueError(f"{label}: {LEARNED_KEEPER!r} needs a keeper run folder (and no --baselines-only)")
        if k not in known:
            raise ValueError(f"{label}: {k!r} is not a keeper (known: {', '.join(known)})")
    # The order of `known`, each once: the table's rows do not depend on how they were listed.
    return tuple(k for k in known if k in keepers)


def shot_set_config(config: Mapping[str, Mapping[str, Any]], shot_set: str) -> dict:
    """`config` with the Keeper task's scenario of the shot set."""
    if shot_set not in SHOT_SETS:
        raise ValueError(f"shot_set = {shot_set!r} must be one of {SHOT_SETS}")
    return config_lib.merge(config, {"keeper_task": {"scenario": shot_set}})


def _columns(result) -> dict[str, np.ndarray]:
    missing = [name for name in METRICS if name not in result.metrics]
    if missing:
        raise RuntimeError(f"the core's keeper metrics lack {missing} (it reports {sorted(result.metrics)})")
    return {name: np.asarray(result.metrics[name], dtype=np.float64) for name in METRICS}


def benchmark(
    run_dir: str | os.PathLike | None = None,
    *,
    out: str | os.PathLike | None = None,
    shots: int = DEFAULT_SHOTS,
    seed: int = 0,
    preset: str | None = None,
    keepers: Sequence[str] | str | None = None,
    overrides: Mapping[str, Any] | None = None,
    baselines_only: bool = False,
    threads: int = 0,
    resamples: int = DEFAULT_RESAMPLES,
    plot: bool = True,
    paper_episodes: int = PAPER_EPISODES,
    progress: bool = False,
    stream: TextIO | None = None,
    flags: str = "",
) -> dict[str, Any]:
    """Benchmarks the keepers on both shot sets; writes benchmark.json, .md and .png into `out`
    (default: the run folder) and returns what benchmark.json holds.

    `run_dir`: a keeper run folder, whose learned agents (every seed) join as ``learned``, and
    whose config the shot sets use unless `preset` is given (without a run: the nao preset).
    `keepers` picks a subset (names or "a,b"). `threads` plays keepers at once (0: one per core).
    `paper_episodes`: the training episodes of paper_fused's behaviours. `overrides` ("section.key"
    values) change the world the shots are played in, e.g. the ball's rolling deceleration drawn
    per episode (``ball.world_deceleration_min_mm_s2`` / ``_max_``), for every keeper alike.
    `flags` = "--" names command-line flags in errors instead of the arguments.
    """
    log = stream if stream is not None else sys.stderr
    shots = _check_int("shots", shots, 1, MAX_SHOTS, flags)
    seed = _check_int("seed", seed, 0, 2**64 - 1 - BENCHMARK_SEED_OFFSET, flags)
    threads = _check_int("threads", threads, 0, 1024, flags)
    resamples = _check_int("resamples", resamples, 1, 10**6, flags)
    paper_episodes = _check_int("paper_episodes", paper_episodes, 1, 10**7, flags)
    stream_seed = seed + BENCHMARK_SEED_OFFSET
    if TASK not in BASELINES:
        raise ValueError("this build's core has no native runs of the keeper task")
    info, weights = None, []
    if run_dir is not None:
        run_dir = runs.check_run_dir(run_dir)
        info = runs.read_json(run_dir / runs.RUN_FILE)
        if info["task"] != TASK:
            raise ValueError(f"{str(run_dir)!r} is not a keeper run: its task is {info['task']!r} "
                             f"(benchmark needs a run of `splkeeper train {TASK}`)")
        if int(info["seed"]) == stream_seed:
            raise ValueError(f"seed {seed} plays the scene streams of seed {stream_seed}, the training seed of "
                             f"{str(run_dir)!r}; choose another {'--seed' if flags else 'seed'}")
        if not baselines_only:
            from splkeeper.experiments.evaluate import load_weights

            weights = load_weights(run_dir, int(info["seeds"]))
    chosen = _keepers(keepers, bool(weights), flags)
    if preset is not None:
        known = config_lib.presets()
        if preset not in known:
            raise ValueError(f"{'--preset' if flags else 'preset ='} {preset!r} is unknown (known presets: {', '.join(known)})")
        base, config_from = config_lib.load_preset(preset), f"preset {preset}"
    elif run_dir is not None:
        base, config_from = runs.read_config(run_dir), f"run {run_dir.name}"
    else:
        base, config_from = config_lib.load_preset(PRESET_WITHOUT_RUN), f"preset {PRESET_WITHOUT_RUN}"
    if overrides:
        try:
            base = config_lib.merge(base, overrides)
            config_lib.check(base, TASK)
        except ValueError as error:
            raise ValueError(f"{'--set' if flags else 'overrides'}: {error}") from None
        config_from += " with " + ", ".join(f"{k}={v}" for k, v in config_lib.flatten(overrides).items())
    configs = {shot_set: shot_set_config(base, shot_set) for shot_set in SHOT_SETS}
    for shot_set, config in configs.items():
        config_lib.check(config, TASK)
    if out is None:
        if run_dir is None:
            raise ValueError(f"a benchmark without a run folder needs {'--out' if flags else 'out'} (the folder to write)")
        out = run_dir
    out = Path(out)

    fused_seeds = len(weights) or FUSED_SEEDS
    seeded = {LEARNED_KEEPER: (info["agent"] if weights else None, info["settings"] if weights else None, weights)}
    if PAPER_FUSED in chosen:
        if progress:
            log.write(f"benchmark: training paper_fused's positioner and catcher, {fused_seeds} seeds x "
                      f"{paper_episodes} episodes\n")
        fused_settings, fused_weights = train_paper_fused(base, seeds=fused_seeds, seed=seed, episodes=paper_episodes,
                                                          threads=threads)
        seeded[PAPER_FUSED] = (PAPER_FUSED, fused_settings, fused_weights)

    # One native run per (shot set, keeper, seed of a seeded keeper), each with seeds=1: the same shots.
    steps = MAX_EPISODE_STEPS[TASK]
    jobs = []
    for shot_set in SHOT_SETS:
        for keeper in chosen:
            if keeper in seeded:
                agent, settings, agents = seeded[keeper]
                for s, w in enumerate(agents):
                    jobs.append((shot_set, keeper, s, agent, dict(settings=settings, weights=w)))
            else:
                jobs.append((shot_set, keeper, 0, keeper, {}))
    if progress:
        learned_note = f" (learned: {len(weights)} seeds)" if weights and LEARNED_KEEPER in chosen else ""
        log.write(f"benchmark: {', '.join(chosen)}{learned_note} on {len(SHOT_SETS)} shot sets x {shots} shots, "
                  f"seed {seed} (streams of seed {stream_seed}), config of {config_from}\n")

    def play(job):
        shot_set, keeper, seed_index, agent, learned = job
        result = run_native(TASK, agent, config=configs[shot_set], episodes=shots, seeds=1, seed=stream_seed,
                            max_episode_steps=steps, threads=1, learn=False, **learned)
        if progress:
            log.write(f"  {shot_set}: {keeper}{f' seed {seed_index}' if learned else ''} done\n")
        return _columns(result)

    workers = min(len(jobs), threads or os.cpu_count() or 1)
    with ThreadPoolExecutor(max_workers=workers) as pool:
        played = list(pool.map(play, jobs))
    data: dict[str, dict[str, dict[str, np.ndarray]]] = {shot_set: {} for shot_set in SHOT_SETS}
    for (shot_set, keeper, *_), columns in zip(jobs, played):
        rows = data[shot_set].setdefault(keeper, {name: [] for name in METRICS})
        for name in METRICS:
            rows[name].append(columns[name][0])
    data = {shot_set: {keeper: {name: np.stack(rows[name]) for name in METRICS} for keeper, rows in by_keeper.items()}
            for shot_set, by_keeper in data.items()}

    result: dict[str, Any] = {}
    paired: dict[str, Any] = {}
    for index, shot_set in enumerate(SHOT_SETS):
        result[shot_set] = {}
        for keeper in chosen:
            rng = np.random.default_rng(np.random.SeedSequence([stream_seed, index, 0]))
            result[shot_set][keeper] = keeper_figures(
                data[shot_set][keeper], learned=keeper in seeded, resamples=resamples, rng=rng)
        if LEARNED_KEEPER in chosen and REFERENCE in chosen:
            rng = np.random.default_rng(np.random.SeedSequence([stream_seed, index, 1]))
            paired[shot_set] = paired_comparison(
                data[shot_set][LEARNED_KEEPER], data[shot_set][REFERENCE],
                data[shot_set].get(UPPER_BOUND), resamples=resamples, rng=rng)
    if paired:
        result["paired"] = {"learned_minus": REFERENCE, "upper_bound": UPPER_BOUND if UPPER_BOUND in chosen else None,
                            **paired}
    result["settings"] = {
        "shots": shots, "seed": seed, "stream_seed": stream_seed, "seed_offset": BENCHMARK_SEED_OFFSET,
        "shot_sets": {shot_set: {"keeper_task.scenario": shot_set} for shot_set in SHOT_SETS},
        "config_from": config_from, "overrides": config_lib.flatten(overrides) if overrides else {},
        "keepers": list(chosen), "max_episode_steps": steps, "resamples": resamples,
        "level": LEVEL,
        "run": None if run_dir is None else run_dir.name,
        "learned_agent": info["agent"] if weights else None, "learned_seeds": len(weights) if weights else 0,
        "paper_fused": {"seeds": fused_seeds, "episodes": paper_episodes, "training_seed": seed}
        if PAPER_FUSED in chosen else None,
    }
    runs.write_json(out / BENCHMARK_JSON, result)
    runs.atomic_write_text(out / BENCHMARK_MD, benchmark_markdown(result))
    if plot:
        plot_benchmark(result, out / BENCHMARK_PNG)
    return result


# ---------------------------------------------------------------------------------------
# Tables and plot
# ---------------------------------------------------------------------------------------


def _rate(value: Any, digits: int = 3) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"


def _interval(pair: Sequence[Any] | None, digits: int = 3, signed: bool = False) -> str:
    if not pair or any(v is None or not math.isfinite(v) for v in pair):
        return "-"
    form = f"{{:+.{digits}f}}" if signed else f"{{:.{digits}f}}"
    return f"{form.format(pair[0])} to {form.format(pair[1])}"


def shot_set_table(figures: Mapping[str, Mapping[str, Any]]) -> str:
    """The Markdown table of one shot set: one row per keeper."""
    lines = [
        "| keeper | save rate | 95 % interval | on target | goals per shot | needless dives | dives | time down (s) |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for keeper, f in figures.items():
        name = keeper
        if "seed_save_rates" in f:
            name += (f" ({f['agents']} seeds: {_rate(f['seed_save_rate_min'])} / {_rate(f['seed_save_rate_median'])}"
                     f" / {_rate(f['seed_save_rate_max'])})")
        lines.append(
            f"| {name} | {_rate(f['save_rate'])} | {_interval(f['save_rate_ci95'])} | {f['shots_on_target']} | "
            f"{_rate(f['goals_per_shot'])} | {_rate(f['needless_dive_rate'])} | {_rate(f['dive_rate'])} | "
            f"{_rate(f['time_down_s'], 2)} |"
        )
    return "\n".join(lines)


def paired_text(p: Mapping[str, Any], reference: str = REFERENCE) -> str:
    """One shot set's paired comparison in a sentence or two."""
    m = p["mcnemar"]
    text = (f"learned - {reference}: {p['difference']:+.3f} (95 % interval {_interval(p['difference_ci95'], signed=True)}, "
            f"{p['method']}, {p['shots_on_target']} shots on target); McNemar exact p = {m['p_value']:.3g} "
            f"(the seeds' majority vote, which saves {_rate(m['learned_vote_save_rate'])}: learned only {m['learned_only']}, "
            f"{reference} only {m['reference_only']}).")
    if "gap_closed" in p:
        text += (f" Share of the {reference}-to-oracle gap ({_rate(p['upper_bound_minus_reference'])}) closed: "
                 f"{_rate(p['gap_closed'], 2)} (95 % interval {_interval(p['gap_closed_ci95'], 2)}).")
    return text


def benchmark_markdown(result: Mapping[str, Any], heading: str = "##") -> str:
    """benchmark.md: the settings, then per shot set its table and the paired comparison."""
    s = result["settings"]
    parts = [
        f"{s['shots']} shots per set, seed {s['seed']} (scene streams of seed {s['stream_seed']}), config of "
        f"{s['config_from']}; the same shots for every keeper. Save rate: on shots on target; intervals 95 %.",
    ]
    paired = result.get("paired", {})
    for shot_set in SHOT_SETS:
        if shot_set not in result:
            continue
        parts.append(f"{heading} {shot_set}\n\n{shot_set_table(result[shot_set])}")
        if shot_set in paired:
            parts.append(paired_text(paired[shot_set], paired.get("learned_minus", REFERENCE)))
    return "\n\n".join(parts) + "\n"


def plot_benchmark(result: Mapping[str, Any], path: str | os.PathLike) -> Path:
    """benchmark.png: each keeper's save rate with its 95 % interval, one panel per shot set."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    sets = [shot_set for shot_set in SHOT_SETS if shot_set in result]
    keepers = list(result["settings"]["keepers"])
    fig = Figure(figsize=(3.2 + 2.4 * len(sets), 4.0), dpi=150, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, len(sets), sharey=True, squeeze=False)[0]
    x = np.arange(len(keepers))
    for ax, shot_set in zip(axes, sets):
        for i, keeper in enumerate(keepers):
            f = result[shot_set][keeper]
            rate = np.nan if f["save_rate"] is None else f["save_rate"]
            low, high = (np.nan if v is None else v for v in f["save_rate_ci95"])
            yerr = np.maximum([[rate - low], [high - rate]], 0.0)  # a percentile interval may sit off its mean
            ax.errorbar([i], [rate], yerr=yerr, fmt="o", color=f"C{i % 10}", capsize=4,
                        markersize=6, linewidth=1.4)
            if np.isfinite(rate):
                ax.annotate(f"{rate:.3f}", (i, rate), xytext=(7, 0), textcoords="offset points", va="center",
                            fontsize="x-small")
        ax.set_xticks(x, keepers, rotation=30, ha="right")
        ax.set_title(shot_set)
        ax.grid(True, axis="y", alpha=0.35, linewidth=0.6)
        ax.set_xlim(-0.6, len(keepers) - 0.4)
    axes[0].set_ylabel("save rate on shots on target (95 % interval)")
    s = result["settings"]
    fig.suptitle(f"Keeper benchmark: {s['shots']} shots per set, seed {s['seed']}", fontsize="medium")
    out = Path(path)
    with atomic_path(out, suffix=".png") as tmp:
        fig.savefig(tmp, format="png")
    return out


def benchmark_section(
    run_dir: str | os.PathLike | None, *, out: str | os.PathLike, report_dir: str | os.PathLike | None = None,
    **options: Any,
) -> tuple[dict[str, Any], str]:
    """A report's "beyond the paper" section: runs `benchmark` (its options) into `out` and
    returns (benchmark.json's content, the section as Markdown with the plot linked relative to
    `report_dir`, default `out`)."""
    result = benchmark(run_dir, out=out, **options)
    image = Path(out) / BENCHMARK_PNG
    link = os.path.relpath(image, Path(report_dir) if report_dir is not None else Path(out))
    text = ("## Beyond the paper: the joined keeper's benchmark\n\n"
            + benchmark_markdown(result, heading="###")
            + f"\n![save rates per keeper and shot set]({Path(link).as_posix()})\n")
    return result, text

