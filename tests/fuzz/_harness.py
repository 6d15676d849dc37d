"""What the fuzz targets share: the documented exceptions and the libFuzzer entry point.

A target's `one_input(data: bytes)` may raise only what the package documents for bad input
(ValueError, and gymnasium's ResetNeeded for a step without reset); anything else escapes and
atheris reports it as a crash, with the input saved. Run a target with `python FILE [corpus...]
[-max_total_time=30 | -runs=1000000]` (libFuzzer flags), or all of them with run_fuzz.py.
"""

from __future__ import annotations

import contextlib
import sys
from pathlib import Path
from typing import Callable, ContextManager

from gymnasium.error import ResetNeeded

DOCUMENTED = (ValueError, ResetNeeded)


def instrumented_imports() -> ContextManager:
    """Around a target's `import splkeeper`: when the target runs as a fuzzer, instruments
    splkeeper's Python code for coverage, which guides the mutations; nothing when pytest imports
    the target to replay the corpus."""
    main_file = getattr(sys.modules.get("__main__"), "__file__", None) or ""
    if Path(main_file).name.startswith("fuzz_"):
        import atheris

        return atheris.instrument_imports(include=["splkeeper"])
    return contextlib.nullcontext()


def guarded(one_input: Callable[[bytes], None]) -> Callable[[bytes], None]:
    """`one_input` with the documented exceptions swallowed (they are the correct answer)."""

    def run(data: bytes) -> None:
        try:
            one_input(data)
        except DOCUMENTED:
            pass

    return run


def main(one_input: Callable[[bytes], None]) -> None:
    import atheris

    atheris.Setup(sys.argv, guarded(one_input))
    atheris.Fuzz()
