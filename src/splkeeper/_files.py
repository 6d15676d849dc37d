"""Files: atomic writes (a file is written whole or not at all, so a stopped run never leaves half
a file) and the checks of a file given to read (what it is when it is not a regular file)."""

from __future__ import annotations

import contextlib
import os
import re
import stat
import tempfile
from pathlib import Path
from typing import Iterator


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str = "") -> Iterator[Path]:
    """A temporary path beside `path` to write to; renamed onto `path` when the block succeeds,
    removed when it fails. `suffix` keeps writers that look at the extension happy."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = None
    # Inside the try: a Ctrl+C (KeyboardInterrupt) right after the file exists still removes it.
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=suffix, dir=out.parent)
        os.close(fd)
        # mkstemp makes the file private (0600); give it the permissions an ordinary open() would.
        os.chmod(tmp, 0o666 & ~_umask())
        yield Path(tmp)
        os.replace(tmp, out)
    except BaseException:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        raise


# The names atomic_path gives its temporary files: "." + the name + "." + mkstemp's 8 characters.
_TEMPORARY = re.compile(r"\..+\.[a-z0-9_]{8}(\.[A-Za-z0-9]+)?")


def remove_temporaries(folder: str | os.PathLike) -> list[Path]:
    """Removes what atomic_path left below `folder` when a signal came between its file's creation
    and the cleanup (the one bytecode Python cannot guard); returns the paths removed. Only for a
    folder no other process is writing to."""
    removed = []
    for p in Path(folder).rglob(".*"):
        if p.is_file() and _TEMPORARY.fullmatch(p.name):
            p.unlink(missing_ok=True)
            removed.append(p)
    return removed


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Writes `data` to `path` atomically (flushed to disk before the rename)."""
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
    return Path(path)


def check_regular_file(path: str | os.PathLike, what: str) -> Path:
    """`path` if it is a regular file (or a link to one); otherwise ValueError naming `what`
    (e.g. "agent file") and the path and saying what it is instead: missing, a directory, or
    not a regular file (a FIFO, socket or device, which reading would block on or never end)."""
    path = Path(path)
    try:
        mode = path.stat().st_mode
    except (FileNotFoundError, NotADirectoryError):
        raise ValueError(f"{what} {str(path)!r} does not exist") from None
    if stat.S_ISDIR(mode):
        raise ValueError(f"{what} {str(path)!r} is a directory, not a file")
    if not stat.S_ISREG(mode):
        raise ValueError(f"{what} {str(path)!r} is not a regular file (it is a FIFO, socket or device)")
    return path


def read_text(path: str | os.PathLike, what: str) -> str:
    """The UTF-8 text of the regular file `path`; ValueError naming `what` and the path when it
    is not a regular file or not UTF-8 text (e.g. a binary file given as a config)."""
    path = check_regular_file(path, what)
    try:
        return path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as error:
        raise ValueError(f"{what} {str(path)!r} is not UTF-8 text (byte {error.start}: {error.reason})") from None
