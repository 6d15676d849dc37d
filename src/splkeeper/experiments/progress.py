"""The progress bar of native runs (tqdm): episodes, episodes per second, the recent mean reward."""

from __future__ import annotations

import os
import sys
from typing import TextIO

from tqdm import tqdm

# A log file (not a terminal) gets a line every this many seconds, not a redraw per episode batch.
LOG_INTERVAL_S = 5.0


class ProgressBar:
    """The `progress` callback of `run_native` as a tqdm bar on `stream` (nothing when not
    `enabled`). Used as a context manager, it ends its line however the run ends (Ctrl+C too)."""

    def __init__(self, label: str, stream: TextIO | None = None, enabled: bool = True):
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.bar: tqdm | None = None

    def __call__(self, done: int, total: int, recent_mean_reward: float) -> bool:
        if not self.enabled:
            return True
        if self.bar is None:
            tty = bool(getattr(self.stream, "isatty", lambda: False)())
            # A fixed size where a terminal reports none (a pseudo-terminal of size 0): tqdm would hide the bar.
            shape = {"dynamic_ncols": True} if _sized(self.stream) else {"ncols": 80, "nrows": 24}
            self.bar = tqdm(desc=self.label, total=total, unit=" ep", file=self.stream,
                            mininterval=0.1 if tty else LOG_INTERVAL_S, **(shape if tty else {}))
        if recent_mean_reward == recent_mean_reward and done:  # not NaN
            self.bar.set_postfix_str(f"recent mean reward {recent_mean_reward:+.3f}", refresh=False)
        self.bar.update(done - self.bar.n)
        if done >= total:
            self.close()
        return True

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def __enter__(self) -> "ProgressBar":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _sized(stream: TextIO) -> bool:
    try:
        size = os.get_terminal_size(stream.fileno())
    except (AttributeError, OSError, ValueError):
        return False
    return size.columns > 0 and size.lines > 0
