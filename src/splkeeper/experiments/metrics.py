"""The evaluation metrics of each task, under stable names (they are summary.json's keys).

Catch (per policy):
    decision_accuracy   fraction of all decisions that agreed with the catching possibility
                        (the paper's criterion; its reward is 2 * accuracy - 1 per decision)
    mean_reward         the paper's figure: mean over episodes of the reward per decision
    reward_per_step     total reward / total decisions
    save_rate           on-target shots (the kick alone would carry the ball wholly over the goal
                        line inside the mouth) not conceded
    goals_conceded      goals, count over all evaluation episodes
    goal_rate           goals per shot
    unnecessary_blocks  blocks that standing would not have needed, count
    unnecessary_block_rate
    late_blocks         blocks of kicks crossing within the block's reach that still scored, count
    out_of_reach_blocks blocks of kicks crossing beyond the block's reach that scored, count
    block_rate          episodes in which the keeper blocked
    shots, shots_on_target
Position (per policy):
    mean_reward         the paper's figure: mean over episodes of the reward per decision
    angle_error_deg     equation (1) at the end of the episode, mean
    distance_error_mm   |dist_GTR - goalieRef| at the end, mean
    mean_angle_error_deg, mean_distance_error_mm   over all decisions, mean
    time_to_position_s  median time until both errors were within 10 deg and 100 mm
    reached_position_rate  episodes in which that happened
    balls_cleared       episodes in which the keeper touched the ball and it ended >= 200 mm
                        farther from the goal than it started, count; clear_rate per episode
    goals_conceded      balls that went into the own goal, count
Keeper (per policy; `splkeeper benchmark` is its full evaluation):
    mean_reward         mean over episodes of the reward per decision
    save_rate           on-target shots saved (by the keeper, or the ball stopped short)
    goals_conceded, goal_rate   goals, count and per shot
    dive_rate           episodes with a motion (genuflect or jump)
    needless_dive_rate  episodes with a motion that standing would not have needed
    time_down_s         time on the ground per episode, mean
    shots, shots_on_target
Each also carries `<name>_ci95`: the half-width of a 95 % t-interval over seeds where it is a
per-seed average (mean_reward, save_rate, decision_accuracy).
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np

CATCH_METRICS = (
    "decision_accuracy", "mean_reward", "reward_per_step", "save_rate", "goals_conceded", "goal_rate",
    "unnecessary_blocks", "unnecessary_block_rate", "late_blocks", "out_of_reach_blocks", "block_rate", "shots",
    "shots_on_target",
)
POSITION_METRICS = (
    "mean_reward", "angle_error_deg", "distance_error_mm", "mean_angle_error_deg", "mean_distance_error_mm",
    "time_to_position_s", "reached_position_rate", "balls_cleared", "clear_rate", "goals_conceded",
)


KEEPER_METRICS = (
    "mean_reward", "save_rate", "goals_conceded", "goal_rate", "dive_rate", "needless_dive_rate", "time_down_s",
    "shots", "shots_on_target",
)
METRICS = {"catch": CATCH_METRICS, "position": POSITION_METRICS, "keeper": KEEPER_METRICS}


def _ci95(per_seed: np.ndarray) -> float:
    from splkeeper.plots import student_t_quantile

    per_seed = per_seed[np.isfinite(per_seed)]
    n = per_seed.size
    if n < 2:
        return float("nan")
    return float(student_t_quantile(0.975, n - 1) * per_seed.std(ddof=1) / math.sqrt(n))


def _finished(columns: Mapping[str, np.ndarray]) -> np.ndarray:
    return np.isfinite(columns["episode_length"]) & (columns["episode_length"] > 0)


def summarize(task: str, columns: Mapping[str, np.ndarray]) -> dict[str, float]:
    """The task's metrics of (seeds, episodes) columns (a NativeRun's or episodes.csv's)."""
    if task == "catch":
        return _summarize_catch(columns)
    if task == "position":
        return _summarize_position(columns)
    if task == "keeper":
        return _summarize_keeper(columns)
    raise ValueError(f"task = {task!r} must be one of {sorted(METRICS)}")


def _summarize_catch(c: Mapping[str, np.ndarray]) -> dict[str, float]:
    ok = _finished(c)
    length = np.where(ok, c["episode_length"], 0.0)
    agreed = np.where(ok, c["decision_accuracy"] * length, 0.0)
    on_target = np.where(ok, c["shot_on_target"], 0.0)
    goals = np.where(ok, c["goal"], 0.0)
    seeds_reward = np.nanmean(np.where(ok, c["mean_reward"], np.nan), axis=1)
    seeds_accuracy = agreed.sum(axis=1) / np.maximum(length.sum(axis=1), 1)
    seeds_save = 1.0 - (goals * on_target).sum(axis=1) / np.maximum(on_target.sum(axis=1), 1)
    shots = float(ok.sum())
    out = {
        "decision_accuracy": float(agreed.sum() / max(length.sum(), 1)),
        "mean_reward": float(np.nanmean(np.where(ok, c["mean_reward"], np.nan))),
        "reward_per_step": float(np.where(ok, c["episode_return"], 0.0).sum() / max(length.sum(), 1)),
        "save_rate": float(1.0 - (goals * on_target).sum() / max(on_target.sum(), 1)),
        "goals_conceded": float(goals.sum()),
        "goal_rate": float(goals.sum() / max(shots, 1)),
        "unnecessary_blocks": float(np.where(ok, c["unnecessary_block"], 0.0).sum()),
        "unnecessary_block_rate": float(np.where(ok, c["unnecessary_block"], 0.0).sum() / max(shots, 1)),
        "late_blocks": float(np.where(ok, c["late_block"], 0.0).sum()),
        "out_of_reach_blocks": float(np.where(ok, c["block_out_of_reach"], 0.0).sum()),
        "block_rate": float(np.where(ok, c["blocked"], 0.0).sum() / max(shots, 1)),
        "shots": shots,
        "shots_on_target": float(on_target.sum()),
        "mean_reward_ci95": _ci95(seeds_reward),
        "decision_accuracy_ci95": _ci95(seeds_accuracy),
        "save_rate_ci95": _ci95(seeds_save),
    }
    return out


def _summarize_position(c: Mapping[str, np.ndarray]) -> dict[str, float]:
    ok = _finished(c)

    def mean(name: str) -> float:
        values = c[name][ok]
        values = values[np.isfinite(values)]
        return float(values.mean()) if values.size else float("nan")

    reached = c["time_to_position_s"][ok]
    reached = reached[np.isfinite(reached)]
    episodes = max(int(ok.sum()), 1)
    seeds_reward = np.nanmean(np.where(ok, c["mean_reward"], np.nan), axis=1)
    return {
        "mean_reward": mean("mean_reward"),
        "angle_error_deg": mean("final_angle_error_deg"),
        "distance_error_mm": mean("final_distance_error_mm"),
        "mean_angle_error_deg": mean("mean_angle_error_deg"),
        "mean_distance_error_mm": mean("mean_distance_error_mm"),
        "time_to_position_s": float(np.median(reached)) if reached.size else float("nan"),
        "reached_position_rate": float(reached.size / episodes),
        "balls_cleared": float(np.where(ok, c["ball_cleared"], 0.0).sum()),
        "clear_rate": float(np.where(ok, c["ball_cleared"], 0.0).sum() / episodes),
        "goals_conceded": float(np.where(ok, c["goal"], 0.0).sum()),
        "mean_reward_ci95": _ci95(seeds_reward),
    }


def _summarize_keeper(c: Mapping[str, np.ndarray]) -> dict[str, float]:
    ok = _finished(c)
    shots = max(float(ok.sum()), 1.0)
    on_target = np.where(ok, c["shot_on_target"], 0.0)
    saved = np.where(ok, c["saved"], 0.0) * on_target
    goals = np.where(ok, c["goal"], 0.0)
    seeds_reward = np.nanmean(np.where(ok, c["mean_reward"], np.nan), axis=1)
    seeds_save = saved.sum(axis=1) / np.maximum(on_target.sum(axis=1), 1)
    return {
        "mean_reward": float(np.nanmean(np.where(ok, c["mean_reward"], np.nan))),
        "save_rate": float(saved.sum() / max(on_target.sum(), 1)),
        "goals_conceded": float(goals.sum()),
        "goal_rate": float(goals.sum() / shots),
        "dive_rate": float(np.where(ok, c["dived"], 0.0).sum() / shots),
        "needless_dive_rate": float(np.where(ok, c["needless_dive"], 0.0).sum() / shots),
        "time_down_s": float(np.where(ok, c["time_down_s"], 0.0).sum() / shots),
        "shots": float(ok.sum()),
        "shots_on_target": float(on_target.sum()),
        "mean_reward_ci95": _ci95(seeds_reward),
        "save_rate_ci95": _ci95(seeds_save),
    }


def columns_of(run) -> dict[str, np.ndarray]:
    """The (seeds, episodes) columns of a NativeRun, with unfinished episodes as NaN."""
    columns = {
        "episode_return": run.episode_return.astype(np.float64),
        "episode_length": run.episode_length.astype(np.float64),
        "mean_reward": run.mean_reward.astype(np.float64),
        **{name: values.astype(np.float64) for name, values in run.metrics.items()},
    }
    episodes = run.episode_return.shape[1]
    unfinished = np.arange(episodes)[None, :] >= np.asarray(run.completed)[:, None]
    return {name: np.where(unfinished, np.nan, values) for name, values in columns.items()}


def last_episodes(columns: Mapping[str, np.ndarray], count: int) -> dict[str, np.ndarray]:
    """The last `count` finished episodes of every seed (for "the last 100 episodes" figures)."""
    return {name: values[:, -count:] for name, values in columns.items()}


def reward_per_step(columns: Mapping[str, np.ndarray]) -> float:
    """Mean over seeds of (sum of rewards / sum of decisions): the per-step reward of a set of
    episodes, as the Catch acceptance figure is defined."""
    ok = _finished(columns)
    ret = np.where(ok, columns["episode_return"], 0.0).sum(axis=1)
    steps = np.where(ok, columns["episode_length"], 0.0).sum(axis=1)
    return float(np.mean(ret / np.maximum(steps, 1)))
