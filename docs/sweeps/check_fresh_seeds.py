"""A sweep's best settings against TASK_DEFAULTS on fresh seeds (not the sweep's).

Trains both for `--seeds` seeds x `--episodes` episodes natively, from a base seed no sweep
trial used, on the same scenarios (the same base seed for both, so the comparison is paired),
and prints, per setting, the mean reward per episode over each seed's last 100 episodes (the
sweep's score at 1000 episodes; the paper's learning-curve figure) and the reward per decision,
mean over seeds with the 95 % t-interval, and the paired difference best - defaults with its
interval. The last line is one JSON object.

    python docs/sweeps/check_fresh_seeds.py catch docs/sweeps/catch/best.toml
    python docs/sweeps/check_fresh_seeds.py position docs/sweeps/position/best.toml --agent sarsa_decentralized
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from splkeeper import config as config_lib
from splkeeper.agents import TASK_DEFAULTS, run_native
from splkeeper.experiments import metrics as metrics_lib
from splkeeper.plots import student_t_quantile


def interval(per_seed: np.ndarray) -> tuple[float, float]:
    n = per_seed.size
    return float(per_seed.mean()), float(student_t_quantile(0.975, n - 1) * per_seed.std(ddof=1) / np.sqrt(n))


def figures(task: str, agent: str, settings: dict, config: dict, args) -> dict[str, np.ndarray]:
    run = run_native(task, agent, config=config, settings=settings, episodes=args.episodes, seeds=args.seeds,
                     seed=args.seed, threads=0)
    last = metrics_lib.last_episodes(metrics_lib.columns_of(run), 100)
    per_step = np.where(np.isfinite(last["episode_return"]), last["episode_return"], 0.0).sum(axis=1) / np.maximum(
        np.nansum(last["episode_length"], axis=1), 1)
    return {"mean_reward": np.nanmean(last["mean_reward"], axis=1), "reward_per_step": per_step}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("task")
    parser.add_argument("best", help="the sweep's best.toml")
    parser.add_argument("--agent", default="sarsa")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--episodes", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=900_001, help="base seed (fresh: sweeps seed trials by hashes)")
    args = parser.parse_args()

    config = config_lib.resolve("paper", args.best)
    tuned = {("lambda" if k == "lambda_" else k): v for k, v in TASK_DEFAULTS[args.task].items()}
    best = {**tuned, **config_lib.load_agent_table(args.best)}
    results = {"defaults": figures(args.task, args.agent, tuned, config_lib.load_preset("paper"), args),
               "best": figures(args.task, args.agent, best, config, args)}
    out = {"task": args.task, "agent": args.agent, "seeds": args.seeds, "episodes": args.episodes, "seed": args.seed,
           "best_settings": config_lib.load_agent_table(args.best)}
    print(f"{args.task}/{args.agent}: {args.seeds} fresh seeds (base {args.seed}) x {args.episodes} episodes, "
          "last 100 episodes of each seed, mean ± 95 % t-interval over seeds\n")
    print("| settings | mean reward per episode | reward per decision |\n|---|---:|---:|")
    for name, result in results.items():
        cells = []
        for key, values in result.items():
            mean, ci = interval(values)
            out[f"{name}_{key}"], out[f"{name}_{key}_ci95"] = round(mean, 4), round(ci, 4)
            cells.append(f"{mean:.3f} ± {ci:.3f}")
        print(f"| {name} | " + " | ".join(cells) + " |")
    cells = []
    for key in ("mean_reward", "reward_per_step"):
        mean, ci = interval(results["best"][key] - results["defaults"][key])
        out[f"difference_{key}"], out[f"difference_{key}_ci95"] = round(mean, 4), round(ci, 4)
        cells.append(f"{mean:+.3f} ± {ci:.3f}")
    print("| best - defaults (paired) | " + " | ".join(cells) + " |")
    print(json.dumps(out, sort_keys=True))


if __name__ == "__main__":
    main()
