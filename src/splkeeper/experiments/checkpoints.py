"""The checkpoint file: what continues one seed of a training run exactly, versioned and checksummed.

``runs/<name>/checkpoints/seed_<s>.ckpt`` is rewritten atomically every ``--checkpoint-every``
episodes of seed s and when the seed ends. Layout (all integers little-endian), the agent file's
(splkeeper.agents.io) with its own magic:

=========  ======================================================================
bytes      content
=========  ======================================================================
0-7        magic ``b"SPLKCKPT"``
8-11       format version, uint32 (this module writes and reads version 1)
12-15      header length H, uint32
16..16+H   header: UTF-8 JSON object (see below)
then       the weights, ``num_weights`` float64 values, as in the agent file
then       the rows, ``completed`` x ``len(columns)`` float64 values, episode-major
last 4     CRC-32 (zlib) of every byte before it, uint32
=========  ======================================================================

Header keys: ``seed_index``, ``completed`` (episodes of the seed finished: the next one to play),
``num_weights``, ``columns`` (the names of a row: ``episode_return``, ``episode_length``,
``mean_reward`` and the task's episode metrics, as in episodes.csv), ``learners`` (per learner,
one for a joint agent or one per axis: ``rng`` the four xoshiro256++ state words, ``epsilon``,
``temperature``, ``episodes`` learned), and ``run`` (task, agent, seed, episodes of the run it
belongs to). Traces are not stored: they are cleared at every episode's start. A file of another
version, with a bad magic, a wrong checksum, a truncated body or counts that do not match its size
is refused with ValueError.

The file holds every finished row of its seed, so a resumed run writes the same episodes.csv as
one never stopped; the rewrite costs O(episodes so far) per checkpoint.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from splkeeper._files import atomic_path
from splkeeper.agents.io import pack_container, read_container

MAGIC = b"SPLKCKPT"  # in the container of splkeeper.agents.io
CHECKPOINTS_DIR = "checkpoints"
_LEARNER_KEYS = ("rng", "epsilon", "temperature", "episodes")


def checkpoint_path(run_dir: str | os.PathLike, seed_index: int) -> Path:
    return Path(run_dir) / CHECKPOINTS_DIR / f"seed_{seed_index:03d}.ckpt"


def write_checkpoint(
    path: str | os.PathLike, state: Mapping[str, Any], columns: list[str], rows: np.ndarray, run: Mapping[str, Any]
) -> Path:
    """Writes a checkpoint atomically. `state` holds seed_index, completed, weights and learners
    (as the native trainer hands them over); `rows` is (completed, len(columns)). Not flushed to
    disk: a killed process loses nothing once the rename is done, and the final agent files are
    flushed."""
    weights = np.ascontiguousarray(state["weights"], dtype="<f8")
    rows = np.ascontiguousarray(rows, dtype="<f8").reshape(-1, len(columns))
    if rows.shape[0] != int(state["completed"]):
        raise ValueError(f"checkpoint rows = {rows.shape[0]} for completed = {state['completed']}")
    header = {
        "seed_index": int(state["seed_index"]),
        "completed": int(state["completed"]),
        "num_weights": int(weights.size),
        "columns": list(columns),
        "learners": [{k: learner[k] for k in _LEARNER_KEYS} for learner in state["learners"]],
        "run": dict(run),
    }
    data = pack_container(MAGIC, header, weights.tobytes() + rows.tobytes())
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def read_checkpoint(path: str | os.PathLike) -> tuple[dict[str, Any], np.ndarray, np.ndarray]:
    """(header, weights, rows) of a checkpoint file; ValueError naming the file if it is not one."""
    path, header, body = read_container(path, MAGIC, "checkpoint")
    try:
        weights_count, completed = int(header["num_weights"]), int(header["completed"])
        width = len(header["columns"])
        learners = [{k: learner[k] for k in _LEARNER_KEYS} for learner in header["learners"]]
        for learner in learners:
            rng = learner["rng"]
            if not (isinstance(rng, list) and len(rng) == 4 and all(_is_int(w) and 0 <= w < 2**64 for w in rng)):
                raise ValueError(f"rng = {rng!r} must be 4 words in [0, 2**64)")
            if not _is_int(learner["episodes"]) or learner["episodes"] < 0:
                raise ValueError(f"episodes = {learner['episodes']!r} must be an integer >= 0")
            float(learner["epsilon"]), float(learner["temperature"])
        if not _is_int(header["seed_index"]) or not isinstance(header["run"], dict):
            raise ValueError("seed_index must be an integer and run an object")
    except (ValueError, KeyError, TypeError) as error:
        raise ValueError(f"checkpoint {str(path)!r} has a corrupt header: {error!r}") from None
    if min(weights_count, completed, width) < 0 or len(body) != 8 * (weights_count + completed * width):
        raise ValueError(f"checkpoint {str(path)!r} is truncated: {len(body)} bytes for its counts")
    values = np.frombuffer(body, dtype="<f8").astype(np.float64)
    header["learners"] = learners
    return header, values[:weights_count], values[weights_count:].reshape(completed, width)


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)
