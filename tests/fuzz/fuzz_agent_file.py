"""Fuzz target: the agent-file reader (splkeeper.SarsaLambda.load) on arbitrary bytes.

The first byte's low bit says whether to fix up the CRC over the rest, so that the mutations
reach the header and the weights instead of dying at the checksum."""

from __future__ import annotations

import os
import struct
import sys
import tempfile
import zlib

sys.path.insert(0, os.path.dirname(__file__))
from _harness import instrumented_imports, main  # noqa: E402

with instrumented_imports():
    import splkeeper  # noqa: E402

_PATH = os.path.join(tempfile.mkdtemp(prefix="fuzz-agent-", dir="/dev/shm" if os.path.isdir("/dev/shm") else None),
                     "agent.splk")


def one_input(data: bytes) -> None:
    if data and data[0] & 1:
        body = data[1:]
        data = body + struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF)
    else:
        data = data[1:]
    with open(_PATH, "wb") as f:
        f.write(data)
    agent = splkeeper.SarsaLambda.load(_PATH)
    # A loaded agent must act on an observation inside its bounds.
    low = agent.observation_space.low
    agent.act(low.astype("float64"))


if __name__ == "__main__":
    main(one_input)
