"""``pool-arena migrate DIR``: a results folder written by an older pool_marl, rewritten
in the current schema (:data:`pool_marl.records.SCHEMA_VERSION`).

The readers of old forms live here only (:func:`pool_marl.records.upgrade_record`,
:func:`evaluation.config.upgrade_config`); the loaders refuse those forms with a line
naming this command. Every file of the folder (a league: its pair folders too) is
upgraded and checked against the current schema before anything is written; one that
fails is refused and nothing changes. Each rewritten file is first copied to
``NAME.bak`` (a folder that already holds one is refused: an earlier migration's
backup is never overwritten) and then replaced atomically. The records are locked
while this runs (as a run locks them, which also drops a last line cut short), so a
match running on the folder cannot interleave.
"""

from __future__ import annotations

import contextlib
import json
import shutil
from pathlib import Path

from evaluation import records as rec_io
from evaluation.config import KINDS, LEAGUE_CONFIG, MATCH_CONFIG, MatchConfig, folder_kind, upgrade_config
from pool_marl.records import upgrade_record

BACKUP = ".bak"


def _config_text(path: Path, kind: str) -> tuple[str, object]:
    """The upgraded config's text and the config."""
    try:
        stored = upgrade_config(json.loads(path.read_text()))
        config = KINDS[kind][1].from_dict(stored)
    except (ValueError, KeyError, TypeError, RecursionError) as e:
        raise ValueError(f"{path}: cannot migrate ({e})") from None
    kept = {k: stored[k] for k in ("sprt",) if k in stored}  # a match's sequential test (evaluation.match)
    return json.dumps({**config.to_dict(), **kept}, indent=2) + "\n", config


def _records_text(path: Path, match: MatchConfig) -> str:
    """The upgraded records' text (complete lines only; a line cut short is dropped)."""
    out = []
    for n, line in rec_io.complete_lines(path.read_bytes()):
        try:
            record = rec_io.check_match_record(upgrade_record(json.loads(line)))
            rec_io.check_belongs(record, match)
            out.append(rec_io.dumps(record.to_dict()))
        except (ValueError, RecursionError) as e:
            raise ValueError(f"{path}:{n}: cannot migrate ({e})") from None
    return "".join(line + "\n" for line in out)


def _plan(folder: Path) -> dict[Path, str]:
    """Every file of the run in ``folder`` -> its text in the current schema."""
    kind = folder_kind(folder)
    if kind is None:
        raise ValueError(f"{folder}: no {MATCH_CONFIG} or {LEAGUE_CONFIG} (not a pool-arena results folder)")
    name = KINDS[kind][0]
    text, config = _config_text(folder / name, kind)
    plan = {folder / name: text}
    if kind == "match":
        matches = [(folder, config)]
    else:
        matches = [(folder / config.pair_dir(i, j), config.match(i, j)) for i, j in config.pairs()
                   if folder_kind(folder / config.pair_dir(i, j)) == "match"]
    for d, match in matches:
        if d != folder:
            plan[d / MATCH_CONFIG] = _config_text(d / MATCH_CONFIG, "match")[0]
        if (d / rec_io.RECORDS).is_file():
            plan[d / rec_io.RECORDS] = _records_text(d / rec_io.RECORDS, match)
    return plan


def migrate(folder: str | Path) -> list[Path]:
    """Rewrite the files of ``folder`` that are not in the current schema; the files
    rewritten (none: the folder was current).

    Raises:
        ValueError: one line: not a results folder, a file that cannot be upgraded (it
            names the file and line), a backup already there, or a run writing the folder.
    """
    folder = Path(folder)
    with contextlib.ExitStack() as locks:
        for d in [folder, *folder.iterdir()] if folder.is_dir() else []:
            if (d / rec_io.RECORDS).is_file():
                locks.enter_context(rec_io.RecordWriter(d / rec_io.RECORDS))
        changed = {p: text for p, text in _plan(folder).items() if p.read_text() != text}
        taken = [p for p in changed if p.with_name(p.name + BACKUP).exists()]
        if taken:
            raise ValueError(f"{taken[0].with_name(taken[0].name + BACKUP)} exists (an earlier migration's backup); "
                             "move it away first")
        for path, text in changed.items():
            shutil.copy2(path, path.with_name(path.name + BACKUP))
            tmp = path.with_name(path.name + ".tmp")
            tmp.write_text(text, encoding="utf-8")
            tmp.replace(path)
    return list(changed)
