"""Run folders: what a training run leaves behind, written atomically.

``runs/<name>/`` holds

- ``config.toml``: the resolved config (every section), enough to rebuild the env;
- ``run.json``: task, agent, learner settings, budget, seeds, status and episodes completed per
  seed. The status is ``running`` (with the process id ``pid`` on ``host``; read as
  ``interrupted`` once that process is gone, see `status_of`), ``finished``, ``interrupted``
  (Ctrl+C, SIGTERM or a killed process: ``splkeeper train --resume`` continues it) or
  ``failed`` (with the ``reason``); ``diverged`` names the seeds stopped on non-finite weights;
- ``episodes.csv``: one row per (seed, episode) with the return, length, mean reward and
  the task's episode metrics (written when training ends or is interrupted);
- ``checkpoints/seed_<s>.ckpt``: what continues seed s exactly, every ``checkpoint_every``
  episodes and at its end (splkeeper.experiments.checkpoints format);
- ``agents/seed_<s>.splk``: the learned agent of every seed, written when the seed finishes
  (splkeeper.agents.io format);
- ``summary.json``: training figures and the evaluation metrics of the learned policy and of
  every baseline (see splkeeper.experiments.metrics for the names);
- ``learning_curve.png`` and other plots, and renders.

Everything is rebuilt from the folder alone: ``evaluate`` and ``plot`` need nothing else.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import re
import socket
import time
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from splkeeper import config as config_lib
from splkeeper._files import atomic_write_bytes

RUN_FORMAT = "splkeeper-run"
RUN_FORMAT_VERSION = 1
CONFIG_FILE = "config.toml"
RUN_FILE = "run.json"
EPISODES_FILE = "episodes.csv"
SUMMARY_FILE = "summary.json"
AGENTS_DIR = "agents"


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    return atomic_write_bytes(path, text.encode("utf-8"))


def write_json(path: str | os.PathLike, data: Any) -> Path:
    return atomic_write_text(path, json.dumps(_jsonable(data), indent=2, sort_keys=True) + "\n")


def read_json(path: str | os.PathLike) -> Any:
    path = Path(path)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ValueError(f"{str(path)!r} does not exist") from None
    except json.JSONDecodeError as error:
        raise ValueError(f"{str(path)!r} is not valid JSON: {error}") from None


def _jsonable(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None  # JSON has no NaN; missing figures are null
    return value


def status_of(info: Mapping[str, Any]) -> str | None:
    """run.json's status as it stands: ``running`` of a process that is gone is ``interrupted``
    (a killed run), and the ``complete`` of older folders is ``finished``."""
    status = info.get("status")
    if status == "complete":
        return "finished"
    if status == "running" and info.get("host") == socket.gethostname() and not _alive(info.get("pid")):
        return "interrupted"
    return status


def _alive(pid: Any) -> bool:
    if isinstance(pid, bool) or not isinstance(pid, int) or pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process
        return True
    return True


def run_name(task: str, agent: str, seed: int) -> str:
    """`<task>-<agent>-s<seed>-<UTC time>`: sortable and unique enough for one user."""
    return f"{task}-{agent}-s{seed}-{time.strftime('%Y%m%d-%H%M%S', time.gmtime())}"


def new_run_dir(root: str | os.PathLike, name: str) -> Path:
    """Creates runs/<name>/; refuses a name that exists or is not a plain folder name."""
    if not re.fullmatch(r"[A-Za-z0-9._-]+", name) or name in (".", ".."):
        raise ValueError(f"run name = {name!r} must be a plain folder name (letters, digits, . _ -)")
    path = Path(root) / name
    if path.exists():
        raise ValueError(f"run folder {str(path)!r} exists already; choose another --name")
    path.mkdir(parents=True)
    return path


def check_run_dir(path: str | os.PathLike) -> Path:
    """A run folder, or ValueError naming what is missing."""
    path = Path(path)
    if not path.is_dir():
        raise ValueError(f"run folder {str(path)!r} does not exist")
    for name in (CONFIG_FILE, RUN_FILE):
        if not (path / name).is_file():
            raise ValueError(f"{str(path)!r} is not a run folder: {name} is missing")
    info = read_json(path / RUN_FILE)
    if info.get("format") != RUN_FORMAT or info.get("version") != RUN_FORMAT_VERSION:
        raise ValueError(
            f"{str(path / RUN_FILE)!r} is not a {RUN_FORMAT} v{RUN_FORMAT_VERSION} file "
            f"(format {info.get('format')!r}, version {info.get('version')!r})"
        )
    return path


def read_config(path: str | os.PathLike) -> dict:
    return config_lib.load_toml(Path(path) / CONFIG_FILE)


def agent_path(run_dir: str | os.PathLike, seed_index: int) -> Path:
    return Path(run_dir) / AGENTS_DIR / f"seed_{seed_index:03d}.splk"


def write_episodes_csv(path: str | os.PathLike, columns: Mapping[str, np.ndarray], completed: np.ndarray) -> Path:
    """One row per finished (seed, episode); `columns` are (seeds, episodes) arrays."""
    names = list(columns)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["seed", "episode", *names])
    for s, count in enumerate(np.asarray(completed)):
        for e in range(int(count)):
            writer.writerow([s, e, *(_csv_value(columns[n][s, e]) for n in names)])
    return atomic_write_text(path, buffer.getvalue())


def _csv_value(v: Any) -> str:
    v = float(v)
    if math.isnan(v):
        return "nan"
    return repr(int(v)) if v.is_integer() and abs(v) < 2**53 else repr(v)


def read_episodes_csv(path: str | os.PathLike) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """(columns as (seeds, episodes) arrays with NaN where a seed finished fewer, completed)."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{str(path)!r} does not exist (the run wrote no episodes yet)")
    with path.open(newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if not rows or rows[0][:2] != ["seed", "episode"]:
        raise ValueError(f"{str(path)!r} is not an episodes file (header {rows[0] if rows else None})")
    names = rows[0][2:]
    data = np.array([[float(x) for x in row] for row in rows[1:]], dtype=np.float64).reshape(-1, len(rows[0]))
    seeds = int(data[:, 0].max()) + 1 if len(data) else 0
    episodes = int(data[:, 1].max()) + 1 if len(data) else 0
    completed = np.zeros(seeds, dtype=np.int64)
    columns = {name: np.full((seeds, episodes), np.nan) for name in names}
    for row in data:
        s, e = int(row[0]), int(row[1])
        completed[s] = max(completed[s], e + 1)
        for i, name in enumerate(names):
            columns[name][s, e] = row[2 + i]
    return columns, completed
