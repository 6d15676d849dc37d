"""Training runs: resolve the config, train natively over seeds, write the run folder, evaluate."""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, TextIO

import numpy as np

import splkeeper
from splkeeper import _core
from splkeeper import config as config_lib
from splkeeper.agents import SarsaLambda, run_native, task_settings
from splkeeper.agents.native import LEARNED, MAX_EPISODE_STEPS, NativeRun, native_run_from_raw
from splkeeper.envs.catch import CatchEnv
from splkeeper.envs.position import PositionEnv
from splkeeper.experiments import metrics as metrics_lib
from splkeeper.experiments import runs
from splkeeper.experiments.progress import ProgressBar


@dataclass
class TrainSpec:
    """What a training run does; every field has a command-line flag of the same name."""

    task: str
    """"catch" or "position\""""
    agent: str = "sarsa"
    """"sarsa" (one joint learner) or, for position, "sarsa_decentralized" (one per velocity axis)"""
    preset: str = "paper"
    """shipped preset the config starts from"""
    config_file: str | None = None
    """TOML file applied over the preset"""
    overrides: Mapping[str, Any] | None = None
    """"section.key" config values applied last"""
    settings: Mapping[str, Any] | None = None
    """learner settings over the task's tuned defaults"""
    episodes: int = 1000
    """training episodes per seed (the paper: 1000)"""
    seeds: int = 10
    """independent runs"""
    seed: int = 0
    """base seed: episode scenarios and exploration derive from it"""
    max_episode_steps: int | None = None
    """time limit; default 300 (catch) or 200 (position)"""
    threads: int = 0
    """worker threads (0: one per core)"""


def env_for(task: str, resolved_config: Mapping, **kwargs) -> CatchEnv | PositionEnv:
    """The single env of a task built from a resolved config (as stored in a run folder)."""
    if task == "catch":
        return CatchEnv(preset="paper", config=resolved_config, **kwargs)
    return PositionEnv(preset="paper", config=resolved_config, **kwargs)


def agent_header(task: str, agent: str, settings: dict, seed: int, episodes: int, extra: Mapping) -> dict:
    """The agent file header of a natively trained agent (matches SarsaLambda's layout): the
    observation bounds and action sizes are the task's spec under the run's config."""
    decentralized = agent == "sarsa_decentralized"
    config = {"position": {"velocity_levels": int(extra["velocity_levels"])}} if task == "position" else {}
    spec = _core.task_spec(task, config, joint_action=not decentralized)
    low, high = spec["observation"]["low"], spec["observation"]["high"]
    levels, action_type = list(spec["action"]["sizes"]), spec["action"]["kind"]
    return {
        "kind": "sarsa_lambda",
        "observation_low": [float(v) for v in low],
        "observation_high": [float(v) for v in high],
        "action_levels": levels,
        "action_type": action_type,
        "decentralized": decentralized,
        "settings": settings,
        "seed": int(seed),
        "episodes": int(episodes),
        "metadata": {"task": task, "agent": agent, **{k: v for k, v in extra.items()}},
    }


def check_learner_settings(task: str, agent: str, settings: Mapping[str, Any], resolved: Mapping) -> None:
    """Builds the learner once (ValueError naming a bad setting) before anything is written."""
    extra = {"velocity_levels": int(resolved.get("position", {}).get("velocity_levels", 5))}
    header = agent_header(task, agent, dict(settings), 0, 0, extra)
    levels = header["action_levels"]
    _core.SarsaLambdaCore(
        header["observation_low"], header["observation_high"], levels, header["decentralized"], dict(settings), 0
    )


def train(
    spec: TrainSpec,
    runs_root: str | os.PathLike = "runs",
    name: str | None = None,
    *,
    evaluate: bool = True,
    eval_episodes: int = 200,
    plot: bool = True,
    progress: bool = True,
    stream: TextIO | None = None,
) -> Path:
    """Trains `spec`, writes runs/<name>/ and (by default) evaluates and plots; returns the folder.

    A run stopped by KeyboardInterrupt (Ctrl+C; the `splkeeper` command turns SIGTERM into one
    too) keeps what it finished: its episodes, agents and a run.json with status "interrupted";
    then KeyboardInterrupt propagates.
    """
    out = stream if stream is not None else sys.stderr
    if spec.task not in LEARNED:
        raise ValueError(f"task = {spec.task!r} must be one of {sorted(LEARNED)}")
    if spec.agent not in LEARNED[spec.task]:
        raise ValueError(f"agent = {spec.agent!r} cannot be trained on {spec.task} (choose from {LEARNED[spec.task]})")
    resolved = config_lib.resolve(spec.preset, spec.config_file, spec.overrides)
    config_lib.check(resolved, spec.task)
    settings = task_settings(spec.task, spec.settings).to_dict()
    check_learner_settings(spec.task, spec.agent, settings, resolved)
    steps = spec.max_episode_steps or MAX_EPISODE_STEPS[spec.task]
    run_dir = runs.new_run_dir(runs_root, name or runs.run_name(spec.task, spec.agent, spec.seed))
    info = {
        "format": runs.RUN_FORMAT,
        "version": runs.RUN_FORMAT_VERSION,
        "splkeeper_version": splkeeper.__version__,
        "task": spec.task,
        "agent": spec.agent,
        "preset": spec.preset,
        "config_file": spec.config_file,
        "overrides": dict(spec.overrides or {}),
        "settings": settings,
        "episodes": spec.episodes,
        "seeds": spec.seeds,
        "seed": spec.seed,
        "max_episode_steps": steps,
        "status": "running",
        "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    runs.atomic_write_text(run_dir / runs.CONFIG_FILE, config_lib.to_toml(resolved))
    runs.write_json(run_dir / runs.RUN_FILE, info)
    bar = ProgressBar(f"train {spec.task}/{spec.agent}", stream=out, enabled=progress)
    started = time.perf_counter()
    interrupted: BaseException | None = None
    try:
        with bar:
            result = run_native(
                spec.task, spec.agent, config=resolved, settings=settings, episodes=spec.episodes, seeds=spec.seeds,
                seed=spec.seed, max_episode_steps=steps, threads=spec.threads, learn=True, progress=bar,
            )
    except KeyboardInterrupt as error:
        result = getattr(error, "partial_result", None)
        if isinstance(result, dict):  # interrupted inside the core's own callback glue
            result = native_run_from_raw(spec.task, spec.agent, result, settings)
        if result is None:
            info.update(status="interrupted", elapsed_s=time.perf_counter() - started)
            runs.write_json(run_dir / runs.RUN_FILE, info)
            raise
        interrupted = error
    elapsed = time.perf_counter() - started
    _write_training(run_dir, spec, resolved, settings, result)
    info.update(
        status="interrupted" if interrupted else "complete",
        completed=[int(c) for c in result.completed],
        elapsed_s=elapsed,
        steps=int(np.asarray(result.episode_length).sum()),
        finished_utc=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    )
    runs.write_json(run_dir / runs.RUN_FILE, info)
    if interrupted:
        out.write(f"\ninterrupted: {run_dir} keeps {int(np.sum(result.completed))} finished episodes\n")
        raise interrupted
    if evaluate:
        from splkeeper.experiments.evaluate import evaluate_run

        evaluate_run(run_dir, episodes=eval_episodes, progress=progress, stream=out)
    if plot:
        from splkeeper.experiments.plotting import plot_run

        plot_run(run_dir)
    return run_dir


def _write_training(run_dir: Path, spec: TrainSpec, resolved: Mapping, settings: dict, result: NativeRun) -> None:
    columns = metrics_lib.columns_of(result)
    runs.write_episodes_csv(run_dir / runs.EPISODES_FILE, columns, result.completed)
    extra = {"preset": spec.preset}
    if spec.task == "position":
        extra["velocity_levels"] = int(resolved["position"].get("velocity_levels", 5))
    from splkeeper.agents.io import write_agent_file

    for s, weights in enumerate(result.weights):
        if weights is None or int(result.completed[s]) == 0:
            continue
        header = agent_header(spec.task, spec.agent, settings, spec.seed + s, int(result.completed[s]), extra)
        write_agent_file(runs.agent_path(run_dir, s), header, weights)


def load_agents(run_dir: str | os.PathLike) -> list[SarsaLambda]:
    """The learned agent of every seed of a run folder, in seed order."""
    folder = Path(run_dir) / runs.AGENTS_DIR
    files = sorted(folder.glob("seed_*.splk"))
    if not files:
        raise ValueError(f"{str(run_dir)!r} holds no trained agents ({runs.AGENTS_DIR}/seed_*.splk)")
    return [SarsaLambda.load(f) for f in files]
