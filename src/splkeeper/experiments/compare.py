"""Comparison of runs of one task: every run's learned policy (greedy) and the task's hand-coded
keepers on the same evaluation scenarios, in one table.

"The same scenarios" means one evaluation seed, one episode budget and one number of seeds for
every policy: the seeds count is the smallest over the runs, the config and time limit are the
first run's. Runs of different tasks are refused.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Mapping, Sequence

from splkeeper.agents import run_native
from splkeeper.agents.native import BASELINES
from splkeeper.experiments import metrics as metrics_lib
from splkeeper.experiments import runs
from splkeeper.experiments.evaluate import EVALUATION_SEED_OFFSET, load_weights

# The columns of the evaluation tables (metric names as in summary.json), per task.
TABLE_METRICS: dict[str, tuple[str, ...]] = {
    "catch": (
        "decision_accuracy", "save_rate", "goals_conceded", "unnecessary_blocks", "late_blocks",
        "out_of_reach_blocks", "mean_reward", "reward_per_step",
    ),
    "position": (
        "mean_reward", "angle_error_deg", "distance_error_mm", "reached_position_rate", "time_to_position_s",
        "balls_cleared", "goals_conceded",
    ),
    "keeper": ("save_rate", "goals_conceded", "dive_rate", "needless_dive_rate", "time_down_s", "mean_reward"),
}
_PERCENT = {"decision_accuracy", "save_rate", "goal_rate", "block_rate", "unnecessary_block_rate",
            "reached_position_rate", "clear_rate", "dive_rate", "needless_dive_rate"}
_COUNTS = {"goals_conceded", "unnecessary_blocks", "late_blocks", "out_of_reach_blocks", "balls_cleared", "shots",
           "shots_on_target"}
_DIGITS = {"angle_error_deg": 1, "distance_error_mm": 0, "mean_angle_error_deg": 1, "mean_distance_error_mm": 0,
           "time_to_position_s": 1, "time_down_s": 2}


def format_metric(name: str, metrics: Mapping[str, float]) -> str:
    """One metric for a table: rates in %, counts as integers, mean reward with its 95 % CI."""
    value = metrics.get(name)
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    if name in _PERCENT:
        return f"{100.0 * value:.1f} %"
    if name in _COUNTS:
        return f"{int(round(value))}"
    if name in _DIGITS:
        return f"{value:.{_DIGITS[name]}f}"
    text = f"{value:.3f}"
    ci = metrics.get(f"{name}_ci95")
    if ci is not None and isinstance(ci, (int, float)) and math.isfinite(ci):
        text += f" ± {ci:.3f}"
    return text


def format_table(header: Sequence[str], rows: Sequence[Sequence[str]], *, markdown: bool = False,
                 numeric: bool = True) -> str:
    """A plain-text table (columns aligned; with `numeric`, all but the first right-aligned) or a
    Markdown one."""
    if markdown:
        rule = "---:" if numeric else "---"
        lines = ["| " + " | ".join(header) + " |", "|" + "|".join(["---"] + [rule] * (len(header) - 1)) + "|"]
        lines += ["| " + " | ".join(row) + " |" for row in rows]
        return "\n".join(lines)
    widths = [max(len(str(cell)) for cell in column) for column in zip(header, *rows)]

    def line(cells: Sequence[str]) -> str:
        first = str(cells[0]).ljust(widths[0])
        rest = [str(c).rjust(w) if numeric else str(c).ljust(w) for c, w in zip(cells[1:], widths[1:])]
        return "  ".join([first, *rest]).rstrip()

    return "\n".join([line(header), "  ".join("-" * w for w in widths), *(line(row) for row in rows)])


def ordered(task: str, names) -> list[str]:
    """Policy names in table order: the learned ones first, then the task's baselines in the
    order of splkeeper.agents.BASELINES (summary.json stores them sorted)."""
    names = list(names)
    baselines = [b for b in BASELINES.get(task, ()) if b in names]
    learned = [n for n in names if n not in baselines]
    return sorted(learned, key=lambda n: n != "learned") + baselines


def policies_table(task: str, policies: Mapping[str, Mapping[str, float]], *, markdown: bool = False,
                   label: str = "policy") -> str:
    """The evaluation table of a task: one row per policy (label -> metrics)."""
    columns = TABLE_METRICS[task]
    rows = [[name, *(format_metric(c, policies[name]) for c in columns)] for name in ordered(task, policies)]
    return format_table([label, *columns], rows, markdown=markdown)


def _labels(folders: Sequence[Path], agents: Sequence[str]) -> list[str]:
    """Each run's folder name (its path where two runs share a name), with the agent unless the
    name already says it."""
    names = [f.name for f in folders]
    labels = [f.name if names.count(f.name) == 1 else str(f) for f in folders]
    return [label if agent in label else f"{label} [{agent}]" for label, agent in zip(labels, agents)]


def compare_runs(
    run_dirs: Sequence[str | os.PathLike],
    *,
    episodes: int = 200,
    seed: int | None = None,
    baselines: bool = True,
) -> dict:
    """Evaluates the learned policy of every run and the baselines on the same scenarios.

    Returns a dict with ``task``, ``episodes``, ``seeds``, ``seed``, ``max_episode_steps``,
    ``config_from`` (the run whose config every policy is evaluated in), ``notes`` (e.g. runs
    whose configs differ from it) and ``policies``: label -> {"kind": "learned" or "baseline",
    "agent", "run" (learned only), "metrics"}. The default seed is the first run's evaluation
    seed, so comparing one run reproduces `evaluate_run`'s figures.
    """
    if not run_dirs:
        raise ValueError("RUN: compare needs at least one run folder")
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"episodes = {episodes!r} must be a positive integer")
    folders = [runs.check_run_dir(r) for r in run_dirs]
    infos = [runs.read_json(f / runs.RUN_FILE) for f in folders]
    tasks = sorted({info["task"] for info in infos})
    if len(tasks) > 1:
        listing = ", ".join(f"{str(f)!r} ({info['task']})" for f, info in zip(folders, infos))
        raise ValueError(f"runs of different tasks cannot be compared: {listing}; compare runs of one task")
    task = tasks[0]
    config = runs.read_config(folders[0])
    notes = []
    for folder in folders[1:]:
        if runs.read_config(folder) != config:
            notes.append(f"{folder.name}'s config differs from {folders[0].name}'s; every policy plays "
                         f"{folders[0].name}'s scenarios")
    steps = int(infos[0]["max_episode_steps"])
    weights = [load_weights(f, int(info["seeds"])) for f, info in zip(folders, infos)]
    seeds = min(len(w) for w in weights)
    eval_seed = int(infos[0]["seed"]) + EVALUATION_SEED_OFFSET if seed is None else seed
    if isinstance(eval_seed, bool) or not isinstance(eval_seed, int) or eval_seed < 0:
        raise ValueError(f"seed = {seed!r} must be a non-negative integer")
    common = dict(config=config, episodes=episodes, seeds=seeds, seed=eval_seed, max_episode_steps=steps)
    policies: dict[str, dict] = {}
    for label, folder, info, w in zip(_labels(folders, [i['agent'] for i in infos]), folders, infos, weights):
        result = run_native(task, info["agent"], settings=info["settings"], learn=False, weights=w[:seeds], **common)
        policies[label] = {
            "kind": "learned", "agent": info["agent"], "run": str(folder),
            "metrics": metrics_lib.summarize(task, metrics_lib.columns_of(result)),
        }
    if baselines:
        for baseline in BASELINES[task]:
            result = run_native(task, baseline, learn=False, **common)
            policies[baseline] = {
                "kind": "baseline", "agent": baseline,
                "metrics": metrics_lib.summarize(task, metrics_lib.columns_of(result)),
            }
    return {
        "task": task,
        "episodes": episodes,
        "seeds": seeds,
        "seed": eval_seed,
        "max_episode_steps": steps,
        "config_from": str(folders[0]),
        "notes": notes,
        "policies": policies,
    }


def comparison_table(comparison: Mapping, *, markdown: bool = False) -> str:
    """The table of a `compare_runs` result."""
    metrics = {label: p["metrics"] for label, p in comparison["policies"].items()}
    return policies_table(comparison["task"], metrics, markdown=markdown)


def to_json(comparison: Mapping) -> str:
    """A `compare_runs` result as JSON (missing figures, NaN, as null)."""
    import json

    def clean(value):
        if isinstance(value, Mapping):
            return {str(k): clean(v) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return [clean(v) for v in value]
        if isinstance(value, float) and not math.isfinite(value):
            return None
        return value

    return json.dumps(clean(comparison), indent=2, sort_keys=True)


def gap_closed(value: float, low: float, high: float) -> float:
    """Share of the gap from `low` (e.g. the random keeper) to `high` (the geometric one) that
    `value` closes: 0 at low, 1 at high."""
    if not all(math.isfinite(v) for v in (value, low, high)) or high == low:
        return float("nan")
    return (value - low) / (high - low)
