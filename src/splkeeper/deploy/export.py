"""``splkeeper export``: a run's learned agent as a policy file or a C++ header for the robot."""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from splkeeper import _core
from splkeeper import config as config_lib
from splkeeper._files import atomic_write_bytes
from splkeeper.agents.io import read_agent_file

# "binary": the versioned, checksummed policy file; "header": a C++ header declaring it constexpr.
FORMATS = ("binary", "header")
# The learned agents a policy can be exported from.
_LEARNED = ("sarsa", "sarsa_decentralized", "sarsa_hierarchical")
# The joined keeper is two policies: its positioning learners, then its catching learner
# (deploy/keeper_policy.hpp loads the pair); binary files get these suffixes before theirs.
KEEPER_PARTS = ("positioning", "catching")


def keeper_paths(out: str | os.PathLike) -> tuple[Path, Path]:
    """The two files a keeper's binary export writes for `out`: keeper.splkpol ->
    keeper.positioning.splkpol and keeper.catching.splkpol."""
    out = Path(out)
    return tuple(out.with_name(f"{out.stem}.{part}{out.suffix}") for part in KEEPER_PARTS)


def export_keeper(
    config: Mapping[str, Any], settings: Mapping[str, Any], weights: np.ndarray, *, format: str = "binary",
    name: str = "keeper_policy", comment: str = "splkeeper keeper policy",
) -> tuple[bytes, bytes]:
    """The joined keeper's (positioning, catching) policy bytes of its core settings and weights,
    trained with the resolved `config`; as C++ headers, in namespaces `name`_positioning and
    `name`_catching."""
    _check_format(format, name, comment)
    weights = np.ascontiguousarray(weights, dtype=np.float64)
    return tuple(_core.export_keeper_policies(config_lib.to_core(config, "keeper"), dict(settings), weights, format,
                                              name, comment))


def _check_format(format: str, name: str, comment: str) -> None:
    if format not in FORMATS:
        raise ValueError(f"format = {format!r} must be one of {', '.join(FORMATS)}")
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name or ""):
        raise ValueError(f"name = {name!r} must be a C++ identifier")
    if "\n" in comment:
        raise ValueError("comment must be one line")


def export_agent(
    task: str, config: Mapping[str, Any], header: Mapping[str, Any], weights: np.ndarray, *,
    format: str = "binary", name: str = "splkeeper_policy", comment: str = "splkeeper policy",
) -> bytes:
    """The policy bytes of an agent file's header and weights, trained on `task` ("catch" or
    "position") with the resolved `config` (as a run's config.toml holds it); `name` is the
    header's C++ namespace."""
    _check_format(format, name, comment)
    weights = np.ascontiguousarray(weights, dtype=np.float64)
    return _core.export_policy(task, config_lib.to_core(config, task), dict(header), weights, format, name, comment)


def export_run(
    run_dir: str | os.PathLike, *, seed: int = 0, out: str | os.PathLike, format: str = "binary",
    name: str | None = None,
) -> list[Path]:
    """Writes the policy of seed `seed`'s agent of a run folder to `out` (atomically) and returns
    the files written: `out`, or for a keeper run's binary export its two policies
    (keeper_paths(out)); a keeper's header is one file holding both."""
    from splkeeper.experiments import runs

    run_dir = runs.check_run_dir(run_dir)
    info = runs.read_json(run_dir / runs.RUN_FILE)
    task, agent = info.get("task"), info.get("agent")
    if agent not in _LEARNED:
        raise ValueError(f"{str(run_dir)!r} trained agent {agent!r}; only learned agents ({', '.join(_LEARNED)}) export")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"--seed = {seed!r} must be a non-negative integer")
    path = runs.agent_path(run_dir, int(seed))
    if not path.is_file():
        available = sorted(p.name for p in (run_dir / runs.AGENTS_DIR).glob("seed_*.splk"))
        raise ValueError(f"--seed {seed}: {str(path)!r} does not exist (agents in the run: {', '.join(available) or 'none'})")
    header, weights = read_agent_file(path)
    if name is None:
        name = re.sub(r"[^A-Za-z0-9_]", "_", f"{task}_policy")
    comment = f"{task} policy of run {run_dir.name}, seed {int(seed)} ({agent})"
    if task == "keeper":
        from splkeeper.agents.settings import core_settings

        parts = export_keeper(runs.read_config(run_dir), core_settings(task, header["settings"]), weights, format=format,
                              name=name, comment=comment)
        if format == "header":
            return [atomic_write_bytes(out, parts[0] + b"\n" + parts[1])]
        return [atomic_write_bytes(path, data) for path, data in zip(keeper_paths(out), parts)]
    data = export_agent(task, runs.read_config(run_dir), header, weights, format=format, name=name, comment=comment)
    return [atomic_write_bytes(out, data)]


def policy_status(data: bytes) -> tuple[str, str, str]:
    """(status, field, message) of loading `data` with the C++ runtime: ("ok", "", "") when it loads."""
    return _core.policy_status(bytes(data))
