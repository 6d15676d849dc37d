"""`splkeeper benchmark`: its flags and its handler (the benchmark itself is
splkeeper.experiments.benchmark)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Callable

from splkeeper.cli.arguments import key_value, nonnegative_int, positive_int


def add_benchmark_command(command: Callable[..., argparse.ArgumentParser], exit_codes: str) -> None:
    """Adds the `benchmark` command through the parser's `command(name, summary, description, epilog)`."""
    from splkeeper.experiments import benchmark as lib

    p = command(
        "benchmark", "the joined keeper against the hand-coded keepers on fixed seeded shot sets",
        "Plays every keeper on the same two shot sets, penalty and open_play (keeper_task.scenario), --shots "
        "shots each: the learned keeper of the keeper run RUN (every seed's agent, greedy), the paper's two "
        "learned behaviours fused by B-Human's trigger (paper_fused: trained first, for --paper-episodes, as many "
        "seeds as RUN has) and the core's hand-coded keepers. Per set and keeper: the save rate on shots on target with its 95 % interval "
        "(Wilson; for learned and paper_fused a bootstrap over shots of the seeds' mean), goals per shot, needless "
        "dives, dives and time on the ground; then learned minus bhuman on the same shots (paired bootstrap, "
        "McNemar's exact test) and the share of the bhuman-to-oracle gap closed. Writes benchmark.json, "
        "benchmark.md and benchmark.png into RUN (or --out) and prints the tables.",
        "examples:\n  splkeeper benchmark runs/keeper-sarsa_decentralized-s0-20250101-120000\n"
        "  splkeeper benchmark --out benchmarks/nao --shots 2000 --keepers bhuman,oracle\n\n"
        f"The shots of --seed S are the scene streams of seed S + {lib.BENCHMARK_SEED_OFFSET}, never a training "
        "run's (a run trained on that seed is refused); the same command writes the same benchmark.json.\n\n"
        + exit_codes,
    )
    p.add_argument("run", metavar="RUN", nargs="?", help="keeper run folder (without it: only the hand-coded keepers)")
    p.add_argument("--baselines-only", action="store_true", help="leave RUN's learned keeper out")
    p.add_argument("--out", metavar="DIR", help="folder to write into (default: RUN; needed without RUN)")
    p.add_argument("--shots", type=positive_int, metavar="N", default=lib.DEFAULT_SHOTS, help="shots per shot set")
    p.add_argument("--seed", type=nonnegative_int, metavar="S", default=0, help="benchmark seed (the shot sets)")
    p.add_argument("--preset", metavar="NAME",
                   help=f"shipped preset the shot sets are played in (default: RUN's config; without RUN, "
                   f"{lib.PRESET_WITHOUT_RUN})")
    p.add_argument("--keepers", metavar="K1,K2,...",
                   help="the keepers to play (default: all, i.e. learned, paper_fused and the hand-coded ones)")
    p.add_argument("--paper-episodes", type=positive_int, metavar="N", default=lib.PAPER_EPISODES,
                   help="training episodes of paper_fused's positioner and catcher (the paper's 1000)")
    p.add_argument("--set", dest="sets", metavar="SECTION.KEY=VALUE", action="append", default=[],
                   help="a config value of the world the shots are played in, for every keeper (repeatable), e.g. "
                   "ball.world_deceleration_max_mm_s2=400")
    p.add_argument("--resamples", type=positive_int, metavar="N", default=lib.DEFAULT_RESAMPLES,
                   help="bootstrap resamples of shots")
    p.add_argument("--threads", type=nonnegative_int, metavar="N", default=0, help="keepers played at once (0: one per core)")
    p.add_argument("--json", action="store_true", help="print benchmark.json instead of the tables")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def cmd_benchmark(args: argparse.Namespace) -> int:
    from splkeeper.experiments import benchmark as lib

    result = lib.benchmark(
        args.run, out=args.out, shots=args.shots, seed=args.seed, preset=args.preset, keepers=args.keepers,
        baselines_only=args.baselines_only, threads=args.threads, resamples=args.resamples,
        paper_episodes=args.paper_episodes, overrides=dict(key_value("--set", item) for item in args.sets),
        progress=not args.quiet, stream=sys.stderr, flags="--",
    )
    out = Path(args.out if args.out is not None else args.run)
    if args.json:
        print((out / lib.BENCHMARK_JSON).read_text(encoding="utf-8"), end="")
        return 0
    print(lib.benchmark_markdown(result), end="")
    print(f"\nwritten: {', '.join(str(out / name) for name in (lib.BENCHMARK_JSON, lib.BENCHMARK_MD, lib.BENCHMARK_PNG))}")
    return 0
