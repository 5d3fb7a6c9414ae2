"""Scalars in TensorBoard's event-file format, written without a dependency.

A run's log is ``OUT/tb/events.out.tfevents.<time>.<host>``; ``tensorboard --logdir
OUT`` (TensorBoard installed on its own, e.g. ``uv run --with tensorboard tensorboard
--logdir runs``) shows every run below ``OUT``. The file is a sequence of records, each
``length (uint64 LE) | masked CRC-32C of length (uint32 LE) | data | masked CRC-32C
of data``, the data a serialized ``tensorflow.Event`` protocol buffer: ``wall_time``
(field 1, double), ``step`` (2, int64), ``file_version`` (3, string, the first record:
``brain.Event:2``) or ``summary`` (5) holding ``Summary.Value``\\ s of ``tag`` (1,
string) and ``simple_value`` (2, float). Only what scalars need is encoded here; a
resumed run appends a new file to the same folder (TensorBoard reads them together).
"""

from __future__ import annotations

import socket
import struct
import time
from collections.abc import Iterator
from pathlib import Path

FOLDER = "tb"


def _crc32c_table() -> list[int]:
    table = []
    for n in range(256):
        c = n
        for _ in range(8):
            c = (c >> 1) ^ 0x82F63B78 if c & 1 else c >> 1
        table.append(c)
    return table


_TABLE = _crc32c_table()


def crc32c(data: bytes) -> int:
    """CRC-32C (Castagnoli), the checksum of TFRecord files."""
    c = 0xFFFFFFFF
    for byte in data:
        c = _TABLE[(c ^ byte) & 0xFF] ^ (c >> 8)
    return c ^ 0xFFFFFFFF


def masked_crc(data: bytes) -> int:
    c = crc32c(data)
    return (((c >> 15) | (c << 17)) + 0xA282EAD8) & 0xFFFFFFFF


def _varint(n: int) -> bytes:
    n &= (1 << 64) - 1  # int64 as protobuf encodes it
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        out.append(b | (0x80 if n else 0))
        if not n:
            return bytes(out)


def _key(field: int, wire: int) -> bytes:
    return _varint(field << 3 | wire)


def _bytes_field(field: int, data: bytes) -> bytes:
    return _key(field, 2) + _varint(len(data)) + data


def event(wall_time: float, step: int = 0, *, file_version: str | None = None,
          scalars: dict[str, float] | None = None) -> bytes:
    """A serialized ``Event``: the file's version line, or scalars at ``step``."""
    out = _key(1, 1) + struct.pack("<d", wall_time) + _key(2, 0) + _varint(int(step))
    if file_version is not None:
        out += _bytes_field(3, file_version.encode())
    if scalars:
        values = b"".join(_bytes_field(1, _bytes_field(1, tag.encode()) + _key(2, 5) + struct.pack("<f", float(v)))
                          for tag, v in scalars.items())
        out += _bytes_field(5, values)
    return out


def record(data: bytes) -> bytes:
    """One TFRecord: the length, its checksum, the data, its checksum."""
    length = struct.pack("<Q", len(data))
    return length + struct.pack("<I", masked_crc(length)) + data + struct.pack("<I", masked_crc(data))


class EventLog:
    """Appends scalars to a new event file in ``OUT/tb`` (one file a process)."""

    def __init__(self, out: str | Path):
        folder = Path(out) / FOLDER
        folder.mkdir(parents=True, exist_ok=True)
        now = time.time()
        self.path = folder / f"events.out.tfevents.{int(now)}.{socket.gethostname()}"
        n = 0
        while self.path.exists():  # two logs started within a second
            n += 1
            self.path = folder / f"events.out.tfevents.{int(now)}.{socket.gethostname()}.{n}"
        self.path.write_bytes(record(event(now, file_version="brain.Event:2")))

    def scalars(self, step: int, values: dict[str, float]) -> None:
        """``values`` (tag -> number) at ``step``, written through to the file."""
        with open(self.path, "ab") as f:
            f.write(record(event(time.time(), step, scalars=values)))


def _read_varint(data: bytes, i: int) -> tuple[int, int]:
    shift = n = 0
    while True:
        b = data[i]
        i += 1
        n |= (b & 0x7F) << shift
        shift += 7
        if not b & 0x80:
            return n, i


def _fields(data: bytes) -> Iterator[tuple[int, int, object]]:
    i = 0
    while i < len(data):
        key, i = _read_varint(data, i)
        field, wire = key >> 3, key & 7
        if wire == 0:
            value, i = _read_varint(data, i)
        elif wire == 1:
            value, i = struct.unpack_from("<d", data, i)[0], i + 8
        elif wire == 5:
            value, i = struct.unpack_from("<f", data, i)[0], i + 4
        elif wire == 2:
            n, i = _read_varint(data, i)
            value, i = data[i:i + n], i + n
        else:
            raise ValueError(f"unsupported wire type {wire}")
        yield field, wire, value


def read_scalars(path: str | Path) -> list[tuple[int, str, float]]:
    """``(step, tag, value)`` of every scalar in an event file, the checksums checked
    (``ValueError`` on a damaged record)."""
    data = Path(path).read_bytes()
    out: list[tuple[int, str, float]] = []
    i = 0
    while i < len(data):
        head = data[i:i + 8]
        if len(head) < 8 or struct.unpack("<I", data[i + 8:i + 12])[0] != masked_crc(head):
            raise ValueError(f"{path}: a damaged record at byte {i}")
        n = struct.unpack("<Q", head)[0]
        body = data[i + 12:i + 12 + n]
        if len(body) < n or struct.unpack("<I", data[i + 12 + n:i + 16 + n])[0] != masked_crc(body):
            raise ValueError(f"{path}: a damaged record at byte {i}")
        i += 16 + n
        step = 0
        for field, _, value in _fields(body):
            if field == 2:
                step = int(value)
            elif field == 5:
                for _, _, v in _fields(value):
                    tag, number = "", 0.0
                    for f, _, x in _fields(v):
                        if f == 1:
                            tag = x.decode()
                        elif f == 2:
                            number = float(x)
                    out.append((step, tag, number))
    return out
