"""Records lose nothing: truncated lines, interrupted runs that resume to the same result."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from arena_helpers import SERIAL, SMALL, SMALL_SETTINGS, strip_times

import evaluation
from evaluation import GameSettings, Runner
from evaluation.records import RECORDS, RecordWriter, read_records
from pool_marl.records import GameRecord
from pool_marl.config import GameConfig


OLD = Path(__file__).parents[1] / "pool_marl" / "data" / "games_v1.jsonl"


def _record(game: int) -> dict:
    """A valid game record with index ``game``."""
    return {**json.loads(OLD.read_text().splitlines()[0]), "meta": {"game": game}}


def test_truncated_last_line_is_ignored_and_repaired(tmp_path):
    path = tmp_path / RECORDS
    with RecordWriter(path) as w:
        w.write(GameRecord.from_dict(_record(0)))
        w.write(GameRecord.from_dict(_record(1)))
    with open(path, "a") as f:
        f.write('{"meta": {"game": 2}, "shots": [{"ag')  # a write cut short by a crash
    assert [r.index for r in read_records(path)] == [0, 1]
    with RecordWriter(path) as w:
        w.write(GameRecord.from_dict(_record(2)))
    assert [r.index for r in read_records(path)] == [0, 1, 2]
    assert all(json.loads(line) for line in path.read_text().splitlines())


def test_corrupt_middle_line_raises(tmp_path):
    path = tmp_path / RECORDS
    path.write_text(json.dumps(_record(0)) + "\nnot json\n" + json.dumps(_record(1)) + "\n")
    with pytest.raises(ValueError, match=":2: corrupt"):
        read_records(path)


class _Stop(KeyboardInterrupt):
    pass


def _interrupt_after(n):
    seen = []

    def on_game(record):
        seen.append(record.index)
        if len(seen) == n:
            raise _Stop

    return on_game, seen


@pytest.mark.parametrize("backend", ["serial", "process"])
def test_interrupted_match_resumes_to_the_same_result(tmp_path, backend):
    kw = dict(games=8, seed=21, settings=GameSettings(GameConfig(layout=SMALL)))
    full = evaluation.play_match("random", "random", runner=Runner(backend="serial"), out=tmp_path / "full", **kw)

    out = tmp_path / "cut"
    on_game, seen = _interrupt_after(3)
    with pytest.raises(KeyboardInterrupt):
        evaluation.play_match("random", "random", runner=Runner(workers=2, backend=backend), out=out, on_game=on_game,
                              **kw)
    assert len(read_records(out)) == 3
    with open(out / RECORDS, "a") as f:
        f.write('{"seed": 1, "sho')  # and a crash mid-write on top
    first = set(seen)

    on_game2, replayed = _interrupt_after(99)
    resumed = evaluation.play_match("random", "random", runner=Runner(workers=2, backend=backend), out=out,
                                    on_game=on_game2,
                                    **{**kw, "seed": None})  # the seed comes from match.json
    assert len(replayed) == 5 and not first & set(replayed)  # no finished game played again
    assert strip_times(resumed.records) == strip_times(full.records)
    assert resumed.stats.to_dict()["agents"][0]["overall"] == full.stats.to_dict()["agents"][0]["overall"]
    assert resumed.stats.ends == full.stats.ends
    assert (out / "summary.md").exists() and (out / "summary.json").exists()

    again = evaluation.play_match("random", "random", runner=Runner(backend="serial"), out=out, on_game=on_game2,
                                  **kw)
    assert len(replayed) == 5 and len(again.records) == 8  # nothing left to play


def test_resume_refuses_a_different_match(tmp_path):
    evaluation.play_match("random", "random", games=4, seed=1, runner=SERIAL, out=tmp_path, settings=SMALL_SETTINGS)
    with pytest.raises(ValueError, match="different run"):
        evaluation.play_match("random", "random", games=4, seed=2, runner=SERIAL, out=tmp_path,
                              settings=SMALL_SETTINGS)
