"""Match records on disk: one JSON line per finished game, written so nothing is lost.

The record type itself is :class:`pool_marl.records.GameRecord` (its schema and JSON
form); this module holds a match's records files: reading them back as checked
``GameRecord`` values, appending them, and what a match adds to a record's ``meta``.

Each finished game is appended as one line and flushed to the disk (``fsync``) before
the next is written, so a Ctrl-C, a crash or a power loss loses at most the games that
were still being played. A line cut short by a crash is ignored when reading and cut
off before the next append. Resuming a match reads the records and plays only the game
indices (``meta["game"]``) not yet present.

Every line read back is checked (:func:`check_match_record`: the game record's schema,
then the match's ``meta``; :func:`check_belongs`: the match it sits in), so a hand-edited
or foreign line is one error naming the file and the line, never a traceback or a
standing computed from an impossible game.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from evaluation.schedule import slot
from pool_marl.records import GameRecord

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


MAX_GAMES = 2**31
"""Game indices lie in ``[0, MAX_GAMES)``."""


def check_match_record(d: Any) -> GameRecord:
    """A match's game record read from its JSON form, checked: ``GameRecord``'s schema, and a ``meta`` holding
    ``game`` (an index in ``[0, MAX_GAMES)``); ``match_seed``, ``breaker_agent`` and
    ``agents`` are checked when present (records of single games lack them).

    Raises:
        ValueError: one line naming the field (``record.meta.game: ...``).
    """
    record = GameRecord.from_dict(d)
    meta = d.get("meta")
    if not isinstance(meta, dict):
        raise ValueError("record: missing field 'meta'" if meta is None else "record.meta: expected an object")
    if "game" not in meta:
        raise ValueError("record.meta: missing field 'game'")
    game = meta["game"]
    if isinstance(game, bool) or not isinstance(game, int) or not 0 <= game < MAX_GAMES:
        raise ValueError(f"record.meta.game: expected a game index in [0, 2**31), got {_short(game)}")
    agents = meta.get("agents")
    if agents is not None and not (isinstance(agents, list) and len(agents) == 2
                                   and all(isinstance(a, str) for a in agents)):
        raise ValueError(f"record.meta.agents: expected the match's two labels, got {_short(agents)}")
    breaker = meta.get("breaker_agent")
    if breaker is not None and (isinstance(breaker, bool) or breaker not in (0, 1)):
        raise ValueError(f"record.meta.breaker_agent: expected 0 or 1, got {_short(breaker)}")
    seed = meta.get("match_seed")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int)):
        raise ValueError(f"record.meta.match_seed: expected an integer, got {_short(seed)}")
    if agents is not None and breaker is not None and record.players["player_0"] != agents[breaker]:
        raise ValueError(f"record: player_0 is {record.players['player_0']!r}, but meta says agent {breaker} "
                         f"({agents[breaker]!r}) breaks")
    return record


def check_belongs(record: GameRecord, match: Any) -> None:
    """``ValueError`` unless a checked record is a game of ``match`` (a
    :class:`~evaluation.config.MatchConfig`): its players, seats, group and seed are
    the ones the match's schedule gives its game index, its rules the match's."""
    labels, meta, game = match.labels, record.meta, record.index
    s = slot(match.seed, game)
    seats = [labels[s.breaker], labels[1 - s.breaker]]
    got = [record.players["player_0"], record.players["player_1"]]
    if got != seats or meta.get("agents", list(labels)) != list(labels):
        raise ValueError(f"record: players {got} do not match the match's {list(labels)} "
                         f"(game {game} seats {seats})")
    if meta.get("match_seed", match.seed) != match.seed or record.seed != s.seed:
        raise ValueError(f"record: seed {record.seed} is not game {game}'s of the match seeded {match.seed}")
    if record.groups["player_0"] != s.group:
        raise ValueError(f"record: player_0 owns {record.groups['player_0']!r}; game {game} gives it {s.group!r}")
    if record.rules != match.settings.game.rules_name:
        raise ValueError(f"record: rules {record.rules!r}, the match plays {match.settings.game.rules_name!r}")


def _short(v: Any) -> str:
    text = repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


def read_records(path: str | os.PathLike, match: Any = None) -> list[GameRecord]:
    """All complete records in ``path`` (a ``games.jsonl`` file or its directory), each
    checked by :func:`check_match_record` (and by :func:`check_belongs` against
    ``match``, the folder's MatchConfig, if given).

    A missing file is an empty match. Bytes after the last newline (a write cut short)
    are ignored.

    Raises:
        ValueError: ``<file>:<line>: <what is wrong>`` for the first bad complete line.
    """
    path = Path(path)
    if path.is_dir():
        path = path / RECORDS
    if not path.exists():
        return []
    out = []
    for n, line in complete_lines(path.read_bytes()):
        try:
            record = check_match_record(json.loads(line))
            if match is not None:
                check_belongs(record, match)
        except (ValueError, RecursionError) as e:  # JSONDecodeError is a ValueError
            what = f"corrupt record ({e})" if isinstance(e, json.JSONDecodeError) else str(e)
            raise ValueError(f"{path}:{n}: {what}") from None
        out.append(record)
    return out


def complete_lines(data: bytes) -> Iterator[tuple[int, bytes]]:
    """``(line number, line)`` of every non-blank complete line of a records file's
    bytes; bytes after the last newline (a write cut short) are left out."""
    for k, line in enumerate(data[: data.rfind(b"\n") + 1].split(b"\n")):
        if line.strip():
            yield k + 1, line


def unique_by_game(records: Iterable[GameRecord]) -> dict[int, GameRecord]:
    """Checked records keyed by game index (``meta["game"]``), the first of any duplicate."""
    out: dict[int, GameRecord] = {}
    for r in records:
        out.setdefault(r.index, r)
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

    def write(self, record: GameRecord) -> None:
        self._f.write(dumps(record.to_dict()) + "\n")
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
