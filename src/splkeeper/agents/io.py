"""The agent file: a documented, versioned, checksummed container of weights and settings.

Layout (all integers little-endian):

=========  ======================================================================
bytes      content
=========  ======================================================================
0-7        magic ``b"SPLKAGNT"``
8-11       format version, uint32 (this module writes and reads version 1)
12-15      header length H, uint32
16..16+H   header: UTF-8 JSON object (see below)
then       the weights, ``num_weights`` float64 values, feature-major per learner
last 4     CRC-32 (zlib) of every byte before it, uint32
=========  ======================================================================

Header keys: ``kind`` ("sarsa_lambda"), ``observation_low`` / ``observation_high`` (the feature
bounds), ``action_levels`` (actions per axis), ``action_type`` ("discrete" or
"multidiscrete"), ``decentralized`` (one learner per axis), ``settings`` (the
:class:`~splkeeper.agents.settings.SarsaSettings` as a dict), ``num_weights``, ``episodes``
(episodes learned), and free ``metadata`` (e.g. task, preset, seed). A file of another version,
with a bad magic, a wrong checksum or a truncated body is refused with ValueError, and so is
every malformed header field (a missing key, a wrong type, a value out of range, nesting too
deep to parse, weights that do not match what the settings imply): reading an agent file raises
ValueError naming the file for any bad content, and OSError only when it cannot be read.
"""

from __future__ import annotations

import json
import os
import struct
import zlib
from pathlib import Path
from typing import Any

import numpy as np

from splkeeper._files import atomic_write_bytes, check_regular_file

MAGIC = b"SPLKAGNT"
FORMAT_VERSION = 1
_PREFIX = struct.Struct("<8sII")


def pack_container(magic: bytes, header: dict[str, Any], payload: bytes) -> bytes:
    """The bytes of a splkeeper container (the layout above, with `magic`): the agent file's and
    the checkpoint's (splkeeper.experiments.checkpoints)."""
    header_bytes = json.dumps(header, sort_keys=True).encode("utf-8")
    body = _PREFIX.pack(magic, FORMAT_VERSION, len(header_bytes)) + header_bytes + payload
    return body + struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF)


def read_container(path: str | os.PathLike, magic: bytes, what: str) -> tuple[Path, dict[str, Any], bytes]:
    """(path, header, payload) of a container written by pack_container; refuses a file that is
    not one, of another version, corrupt or truncated with ValueError naming `what` and the path."""
    path = check_regular_file(path, what)
    data = path.read_bytes()
    if data[:8] != magic:
        raise ValueError(f"{str(path)!r} is not a splkeeper {what} (bad magic)")
    if len(data) < _PREFIX.size + 4:
        raise ValueError(f"{what} {str(path)!r} is truncated ({len(data)} bytes)")
    _, version, header_length = _PREFIX.unpack_from(data)
    if version != FORMAT_VERSION:
        raise ValueError(f"{what} {str(path)!r} has format version {version}; this splkeeper reads version {FORMAT_VERSION}")
    (crc,) = struct.unpack_from("<I", data, len(data) - 4)
    if zlib.crc32(data[:-4]) & 0xFFFFFFFF != crc:
        raise ValueError(f"{what} {str(path)!r} is corrupt (checksum mismatch)")
    start = _PREFIX.size
    if start + header_length > len(data) - 4:
        raise ValueError(f"{what} {str(path)!r} is truncated: header length {header_length} exceeds the file")
    try:
        header = json.loads(data[start : start + header_length].decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as error:
        reason = "nested too deeply" if isinstance(error, RecursionError) else str(error)
        raise ValueError(f"{what} {str(path)!r} has a corrupt header: {reason}") from None
    if not isinstance(header, dict):
        raise ValueError(f"{what} {str(path)!r} has a corrupt header: a JSON {type(header).__name__}, not an object")
    return path, header, data[start + header_length : -4]


def write_agent_file(path: str | os.PathLike, header: dict[str, Any], weights: np.ndarray) -> Path:
    """Writes an agent file atomically (temporary file in the same folder, then rename)."""
    weights = np.ascontiguousarray(weights, dtype="<f8")
    header = dict(header, num_weights=int(weights.size))
    return atomic_write_bytes(Path(path), pack_container(MAGIC, header, weights.tobytes()))


def read_agent_file(path: str | os.PathLike) -> tuple[dict[str, Any], np.ndarray]:
    """Reads (header, weights) of an agent file; refuses other versions and corrupt files."""
    path, header, body = read_container(path, MAGIC, "agent file")
    count = header.get("num_weights")
    if isinstance(count, bool) or not isinstance(count, int) or len(body) != 8 * count:
        raise ValueError(f"agent file {str(path)!r} is truncated: {len(body)} weight bytes for {count} weights")
    return header, np.frombuffer(body, dtype="<f8").astype(np.float64)
