"""Ctrl+C and SIGTERM, for the whole of a command: both raise KeyboardInterrupt, which a native
training run answers by keeping what it finished, and the exit code tells them apart."""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from typing import Iterator

from splkeeper.cli.parser import EXIT_SIGINT, EXIT_SIGTERM


def _raise_interrupt(signum, frame):  # noqa: ARG001 - signal handler signature
    # An exception instance (Python's own SIGINT handler raises the bare class from C): the
    # native trainer hands its finished episodes to the exception it sees, and the name of the
    # signal tells 130 (SIGINT) from 143 (SIGTERM).
    raise KeyboardInterrupt(f"signal {signum}")


@contextlib.contextmanager
def stop_signals_interrupt() -> Iterator[None]:
    """SIGINT and SIGTERM raise KeyboardInterrupt inside the block; the handlers before it
    come back after it. Signals already ignored (e.g. SIGINT of a background job) stay ignored."""
    previous = {}
    if threading.current_thread() is threading.main_thread():  # only it may set handlers
        if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            previous[signal.SIGINT] = signal.signal(signal.SIGINT, _raise_interrupt)
        if signal.getsignal(signal.SIGTERM) == signal.SIG_DFL:
            previous[signal.SIGTERM] = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def interrupted(error: KeyboardInterrupt) -> int:
    """Says on stderr which signal stopped the command; returns its exit code."""
    sigterm = str(error) == f"signal {int(signal.SIGTERM)}"
    print(f"\n{'stopped by SIGTERM' if sigterm else 'interrupted'}", file=sys.stderr)
    return EXIT_SIGTERM if sigterm else EXIT_SIGINT
