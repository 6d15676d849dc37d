"""Fuzz target: a TOML config file, as `--config` gives it, resolved over the paper preset and
checked for both tasks (splkeeper.config.resolve and check)."""

from __future__ import annotations

import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from _harness import instrumented_imports, main  # noqa: E402

with instrumented_imports():
    from splkeeper import config  # noqa: E402

_PATH = os.path.join(tempfile.mkdtemp(prefix="fuzz-config-", dir="/dev/shm" if os.path.isdir("/dev/shm") else None),
                     "config.toml")


def one_input(data: bytes) -> None:
    with open(_PATH, "wb") as f:
        f.write(data)
    resolved = config.resolve("paper", _PATH)
    for task in config.TASKS:
        config.check(resolved, task)


if __name__ == "__main__":
    main(one_input)
