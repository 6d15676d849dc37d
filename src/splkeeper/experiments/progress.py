"""A progress bar for native runs: episodes, live episodes/s and the recent mean reward."""

from __future__ import annotations

import contextlib
import signal
import sys
import time
from typing import Iterator, TextIO


class ProgressBar:
    """Redraws one line on a terminal (a line every few seconds elsewhere)."""

    def __init__(self, label: str, stream: TextIO | None = None, enabled: bool = True, width: int = 24):
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.width = width
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.start = time.perf_counter()
        self.last_print = 0.0
        self.last_done = 0
        self.last_time = self.start
        self.rate = 0.0
        self.recent = float("nan")

    def __call__(self, done: int, total: int, recent_mean_reward: float) -> bool:
        now = time.perf_counter()
        if now > self.last_time:
            self.rate = (done - self.last_done) / (now - self.last_time)
        self.last_done, self.last_time = done, now
        if recent_mean_reward == recent_mean_reward and done:  # not NaN
            self.recent = recent_mean_reward
        if not self.enabled:
            return True
        if self.tty or done >= total or now - self.last_print >= 5.0:
            self.last_print = now
            filled = int(self.width * done / max(total, 1))
            bar = "#" * filled + "-" * (self.width - filled)
            line = (
                f"{self.label} [{bar}] {done}/{total} episodes | {self.rate:,.0f} ep/s | "
                f"recent mean reward {self.recent:+.3f} | {now - self.start:.1f} s"
            )
            self.stream.write(("\r" + line) if self.tty else (line + "\n"))
            if self.tty and done >= total:
                self.stream.write("\n")
            self.stream.flush()
        return True


@contextlib.contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """Turns SIGTERM into KeyboardInterrupt so a stopped run can still write what it has."""

    def handler(signum, frame):  # noqa: ARG001 - signal handler signature
        raise KeyboardInterrupt(f"signal {signum}")

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
