"""Wall time of a Ray Tune sweep and Ray's overhead per trial against the native run time.

Runs `splkeeper sweep` on a local Ray: by default the issue's 32-trial Catch sweep (the space
`experiments/spaces/catch.toml`, random search, 2 seeds x 1000 episodes per trial, ASHA on),
with every CPU of the machine. Figures:

- `wall_s`: the whole sweep as a user waits for it, Ray's start included (target < 180 s on 2
  cores); `ray_init_s` of it starting the local Ray, `tune_s` Tune's fit;
- `native_s_per_trial`: mean time a trial spends training natively (run.json's elapsed_s: the C++
  runs of its chunks and the writes of its run folder), `trial_s_per_trial`: mean time Tune
  measured in the trial function;
- `ray_overhead_s_per_trial`: the CPU time each trial took beyond its native run,
  (tune_s x CPUs - sum of native_s) / trials: Tune's scheduling, actor start-up, reporting and
  result logging;
- `plain_native_s`: one native run of the task's tuned settings, 2 seeds x the episodes on one
  thread, without chunks or folder (what a trial would cost with no bookkeeping at all);
- the trials that ran to the end and those ASHA stopped, and the machine's load average before.

    python benchmarks/sweep_overhead.py [--trials 32] [--episodes 1000] [--seeds 2] [--out DIR]

The last line is one JSON object with the figures.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
import tempfile
import time
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import emit, machine  # noqa: E402

SPACE = Path(__file__).resolve().parents[1] / "experiments" / "spaces" / "catch.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--task", default="catch")
    parser.add_argument("--space", default=str(SPACE))
    parser.add_argument("--trials", type=int, default=32)
    parser.add_argument("--episodes", type=int, default=1000)
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", help="sweep folder (default: a temporary one)")
    args = parser.parse_args()

    import ray

    from splkeeper.agents import run_native
    from splkeeper.experiments.sweep import SweepSpec, read_results, sweep

    load = os.getloadavg()
    space = tomllib.loads(Path(args.space).read_text(encoding="utf-8"))
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="sweep-overhead-")) / "sweep"
    cpus = os.cpu_count() or 1
    started = time.perf_counter()
    ray.init(num_cpus=cpus, include_dashboard=False, object_store_memory=200 * 2**20, logging_level=logging.WARNING,
             log_to_driver=False)
    ray_init_s = time.perf_counter() - started
    spec = SweepSpec(args.task, space, episodes=args.episodes, seeds=args.seeds, samples=args.trials, seed=args.seed,
                     search="random")
    tune_started = time.perf_counter()
    sweep(spec, out)
    tune_s = time.perf_counter() - tune_started
    ray.shutdown()
    wall_s = time.perf_counter() - started

    rows = read_results(out)
    native = [float(r["native_s"]) for r in rows]
    trial = [float(r["time_s"]) for r in rows]
    plain_started = time.perf_counter()
    run_native(args.task, "sarsa", episodes=args.episodes, seeds=args.seeds, threads=1)
    plain_native_s = time.perf_counter() - plain_started
    emit({
        **machine(),
        "task": args.task,
        "trials": len(rows),
        "episodes": args.episodes,
        "seeds": args.seeds,
        "trials_finished": sum(r["status"] == "finished" for r in rows),
        "trials_stopped_early": sum(r["status"] == "stopped early" for r in rows),
        "wall_s": round(wall_s, 2),
        "ray_init_s": round(ray_init_s, 2),
        "tune_s": round(tune_s, 2),
        "native_s_per_trial": round(sum(native) / len(native), 3),
        "trial_s_per_trial": round(sum(trial) / len(trial), 3),
        "ray_overhead_s_per_trial": round((tune_s * cpus - sum(native)) / len(rows), 3),
        "plain_native_s": round(plain_native_s, 3),
        "best_score": float(rows[0]["score"]),
        "load_average_1min_before": round(load[0], 2),
        "sweep_folder": str(out),
    })


if __name__ == "__main__":
    main()
