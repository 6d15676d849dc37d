"""Helpers shared by the benchmark scripts: pinning to one core, medians, the JSON line."""

from __future__ import annotations

import json
import os
import platform
import statistics
import time
from typing import Callable


def pin_to_one_core() -> int | None:
    """Pins this process to one core (the issues' figures are single-core); returns it. The core
    is the lowest available one, or SPLKEEPER_BENCH_CORE's (a quieter core on a shared machine)."""
    if not hasattr(os, "sched_setaffinity"):
        return None
    available = os.sched_getaffinity(0)
    chosen = os.environ.get("SPLKEEPER_BENCH_CORE")
    if chosen is not None:
        if not chosen.isdigit() or int(chosen) not in available:
            raise SystemExit(f"SPLKEEPER_BENCH_CORE = {chosen!r} is not one of the available cores {sorted(available)}")
        core = int(chosen)
    else:
        core = min(available)
    os.sched_setaffinity(0, {core})
    return core


def median_rate(run: Callable[[], int], repeats: int, min_seconds: float = 0.0) -> tuple[float, list[float]]:
    """Median of `repeats` rates (items per second) of `run`, which returns its item count."""
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        count = run()
        elapsed = time.perf_counter() - start
        rates.append(count / elapsed)
    return statistics.median(rates), rates


def machine() -> dict:
    from splkeeper import _core

    return {
        "python": platform.python_version(),
        "machine": platform.machine(),
        "cpus": os.cpu_count(),
        "lane_isa": _core.lane_isa(),  # the instruction set of the batch envs' SIMD lanes
    }


def emit(figures: dict) -> None:
    """Prints the figures as one JSON object on the last line."""
    print(json.dumps(figures, sort_keys=True))
