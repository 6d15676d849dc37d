"""A/B of two builds of splkeeper on one benchmark script, run alternately in one session.

A shared machine's speed drifts with its load, so two builds are compared by running the same
benchmark for each in turn, round after round (A B A B ...), and taking each figure's median
over the rounds and the median of the per-round ratios B / A. Each build is a folder that holds
an installed `splkeeper` package (e.g. `pip install --target DIR .` of a commit); `--a` or `--b`
may be `installed` for the package the interpreter imports by default.

    python benchmarks/ab.py --a /tmp/base --b installed --script step_throughput.py --rounds 4

The last line is one JSON object: per figure, the A and B medians and the ratio.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def run_once(build: str, script: str, extra: list[str]) -> dict:
    env = dict(os.environ)
    if build != "installed":
        if not (Path(build) / "splkeeper" / "__init__.py").is_file():
            raise SystemExit(f"--a/--b {build!r} holds no installed splkeeper package")
        env["PYTHONPATH"] = os.pathsep.join([build, str(HERE)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    result = subprocess.run(
        [sys.executable, str(HERE / script), *extra], env=env, capture_output=True, text=True, check=False
    )
    if result.returncode != 0:
        raise SystemExit(f"{script} failed for build {build!r}:\n{result.stderr[-2000:]}")
    return json.loads(result.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--a", required=True, help="folder with build A's splkeeper package, or 'installed'")
    parser.add_argument("--b", required=True, help="folder with build B's splkeeper package, or 'installed'")
    parser.add_argument("--script", required=True, help="benchmark script in benchmarks/, e.g. step_throughput.py")
    parser.add_argument("--rounds", type=int, default=4, help="rounds of A then B")
    parser.add_argument("args", nargs=argparse.REMAINDER, help="arguments passed to the script (after --)")
    args = parser.parse_args()
    if args.rounds < 1:
        raise SystemExit(f"--rounds {args.rounds} must be at least 1")
    extra = [a for a in args.args if a != "--"]
    runs: dict[str, list[dict]] = {"a": [], "b": []}
    for r in range(args.rounds):
        # Alternate which build goes first, so that neither always runs on a warmer machine.
        order = ("a", "b") if r % 2 == 0 else ("b", "a")
        for side in order:
            runs[side].append(run_once(getattr(args, side), args.script, extra))
            print(f"round {r + 1}/{args.rounds} {side} done", file=sys.stderr)
    figures = {}
    names = [k for k, v in runs["a"][0].items() if isinstance(v, (int, float)) and not isinstance(v, bool)]
    for name in names:
        if not all(isinstance(run.get(name), (int, float)) for run in runs["b"]):
            continue
        a = [run[name] for run in runs["a"]]
        b = [run[name] for run in runs["b"]]
        ratios = [y / x for x, y in zip(a, b) if x]
        figures[name] = {
            "a_median": statistics.median(a),
            "b_median": statistics.median(b),
            "b_over_a": statistics.median(ratios) if ratios else None,
        }
        if name.endswith("_per_s") or name.endswith("_ratio"):
            print(f"{name:48s} A {figures[name]['a_median']:>14,.1f}  B {figures[name]['b_median']:>14,.1f}  "
                  f"B/A {figures[name]['b_over_a']:.3f}")
    print(json.dumps({"script": args.script, "rounds": args.rounds, "figures": figures}, sort_keys=True))


if __name__ == "__main__":
    main()
