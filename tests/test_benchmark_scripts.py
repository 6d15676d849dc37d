"""The speed scripts under benchmarks/ run on the installed package and end with one JSON object
of positive measured figures (rates in steps/s, latencies in ns), at sizes small enough for the
suite; their values are not judged here."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"

SMALL_RUNS = {
    "step_throughput.py": ["--repeats", "1", "--num-envs", "8", "--batch-steps", "8", "--single-steps", "200"],
    "train_throughput.py": [
        "--repeats", "1", "--catch-episodes", "50", "--position-episodes", "5",
        "--facade-steps", "500", "--keeper-episodes", "5",
    ],
    "runtime_latency.py": ["--decisions", "200", "--episodes", "5"],
}


@pytest.mark.parametrize("script", sorted(SMALL_RUNS))
def test_benchmark_script_prints_its_figures(script):
    result = subprocess.run(
        [sys.executable, str(BENCHMARKS / script), *SMALL_RUNS[script]],
        capture_output=True, text=True, timeout=300, check=False,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    figures = json.loads(result.stdout.strip().splitlines()[-1])
    measured = {k: v for k, v in figures.items() if k.endswith(("_per_s", "_ns")) and v is not None}
    assert measured, f"{script} printed no measured figure"
    assert all(isinstance(v, (int, float)) and v > 0 for v in measured.values()), measured
