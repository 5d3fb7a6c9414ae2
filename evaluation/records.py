"""Match records on disk: one JSON line per finished game, written so nothing is lost.

Each finished game is appended as one line and flushed to the disk (``fsync``) before
the next is written, so a Ctrl-C, a crash or a power loss loses at most the games that
were still being played. A line cut short by a crash is ignored when reading and cut
off before the next append. Resuming a match reads the records and plays only the game
indices (``meta["game"]``) not yet present.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

try:
    import fcntl
except ImportError:  # Windows: no flock; runs on one folder are not kept apart there
    fcntl = None

RECORDS = "games.jsonl"
"""File name of a match's records inside its output directory."""


def _json_default(o: Any) -> Any:
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def dumps(record: dict[str, Any]) -> str:
    """One record as one JSON line (no newline)."""
    return json.dumps(record, default=_json_default, separators=(",", ":"))


def _complete_length(path: Path) -> int:
    """Bytes up to and including the last newline (the complete lines)."""
    return path.read_bytes().rfind(b"\n") + 1


def read_records(path: str | os.PathLike) -> list[dict[str, Any]]:
    """All complete records in ``path`` (a ``games.jsonl`` file or its directory).

    A missing file is an empty match. Bytes after the last newline (a write cut short)
    are ignored; a corrupt complete line raises ``ValueError``.
    """
    path = Path(path)
    if path.is_dir():
        path = path / RECORDS
    if not path.exists():
        return []
    data = path.read_bytes()
    out = []
    for k, line in enumerate(data[: data.rfind(b"\n") + 1].split(b"\n")):
        if not line.strip():
            continue
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError as e:
            raise ValueError(f"{path}:{k + 1}: corrupt record ({e})") from e
    return out


def unique_by_game(records: Iterable[dict[str, Any]]) -> dict[int, dict[str, Any]]:
    """Records keyed by game index (``meta["game"]``), the first of any duplicate."""
    out: dict[int, dict[str, Any]] = {}
    for r in records:
        out.setdefault(int(r["meta"]["game"]), r)
    return out


class RecordWriter:
    """Appends records to a ``games.jsonl``, each flushed and fsynced.

    The writer holds an exclusive lock on the file while it is open (where the system
    has ``flock``), so a second run on the same folder stops with a clear error instead
    of interleaving its games. Opening then repairs a file whose last line was cut short
    (it is truncated to its last complete line), so an appended record never merges with
    a broken one.

    Raises:
        ValueError: another writer (another run) holds the file.
    """

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._f = open(self.path, "a", encoding="utf-8")
        if fcntl is not None:
            try:
                fcntl.flock(self._f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                self._f.close()
                raise ValueError(f"out: {self.path.parent} is being written by another run right now; "
                                 "wait for it to end, or use another folder") from None
        keep = _complete_length(self.path)
        if keep != self.path.stat().st_size:
            self._f.truncate(keep)

    def write(self, record: dict[str, Any]) -> None:
        self._f.write(dumps(record) + "\n")
        self._f.flush()
        os.fsync(self._f.fileno())

    def close(self) -> None:
        self._f.close()

    def __enter__(self) -> RecordWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def write_json(path: str | os.PathLike, obj: Any) -> None:
    """Write a JSON document atomically (temp file + rename)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(obj, indent=2, default=_json_default) + "\n", encoding="utf-8")
    os.replace(tmp, path)
