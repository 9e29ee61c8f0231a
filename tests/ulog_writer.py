"""Small PX4 ULog files for the tests, written from the "ULog File Format" page of the PX4 guide.

A file is the 16-byte header (the magic ``ULog 01 12 35``, version 1, a start
timestamp in microseconds), the flag-bits message ('B', first, all flags clear),
one format message ('F': ``name:type field;type field;...``) per topic, then one
add-logged message ('A': multi id, message id, name) per topic and the data
messages ('D': message id, the fields packed little-endian in their order), in
time order. Every message starts with its payload size (uint16) and type (char).
"""

from __future__ import annotations

import struct
from pathlib import Path

MAGIC = b"ULog\x01\x12\x35"
_PACK = {
    "uint64_t": "Q", "int64_t": "q", "uint32_t": "I", "int32_t": "i", "uint16_t": "H", "int16_t": "h",
    "uint8_t": "B", "int8_t": "b", "float": "f", "double": "d", "bool": "?",
}  # fmt: skip

#: The fields of the topics the reader uses, as PX4 logs them (a subset; the timestamp first).
GLOBAL_POSITION = [("uint64_t", "timestamp"), ("double", "lat"), ("double", "lon"), ("float", "alt")]
HOME_POSITION = [
    ("uint64_t", "timestamp"),
    ("double", "lat"),
    ("double", "lon"),
    ("float", "alt"),
    ("bool", "valid_alt"),
]
GPS_POSITION = [("uint64_t", "timestamp"), ("uint64_t", "time_utc_usec"), ("int32_t", "fix_type")]


def _message(kind: str, payload: bytes) -> bytes:
    return struct.pack("<HB", len(payload), ord(kind)) + payload


def ulog_bytes(topics: dict[str, tuple[list[tuple[str, str]], list[tuple]]], start_us: int = 0) -> bytes:
    """A ULog file of `topics`: name -> (fields as (type, name), rows as tuples in the fields' order)."""
    out = bytearray(MAGIC + b"\x01" + struct.pack("<Q", start_us))
    out += _message("B", bytes(8) + bytes(8) + struct.pack("<3Q", 0, 0, 0))
    for name, (fields, _) in topics.items():
        out += _message("F", (name + ":" + "".join(f"{t} {n};" for t, n in fields)).encode())
    for msg_id, name in enumerate(topics):
        out += _message("A", struct.pack("<BH", 0, msg_id) + name.encode())
    events = sorted((row[0], msg_id, row) for msg_id, (fields, rows) in enumerate(topics.values()) for row in rows)
    packs = ["<" + "".join(_PACK[t] for t, _ in fields) for fields, _ in topics.values()]
    for _, msg_id, row in events:
        out += _message("D", struct.pack("<H", msg_id) + struct.pack(packs[msg_id], *row))
    return bytes(out)


def write_ulog(path: Path, topics, start_us: int = 0) -> Path:
    """Write :func:`ulog_bytes` to `path`; the path."""
    path.write_bytes(ulog_bytes(topics, start_us))
    return path
