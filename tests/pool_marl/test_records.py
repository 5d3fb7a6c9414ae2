"""One record type: GameRecord / ShotRecord round trips, old records, malformed input."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

from pool_marl import GameRecord, ShotRecord, eight_ball_v0
from pool_marl.replay import replay_data
from pool_marl.table_state import TABLE

OLD = Path(__file__).parent / "data" / "games_v1.jsonl"
"""Records written before the record type moved to pool_marl (evaluation's dicts): a
random game, a forfeit, and a player asking out of range (``requested`` unclipped)."""
SMALL = {"cue": (0.7, TABLE.l / 2), "1": (0.3, 1.2), "9": (0.5, 1.6), "8": (0.2, 0.5)}


def _old() -> list[dict]:
    return [json.loads(line) for line in OLD.read_text().splitlines()]


def test_old_records_read_back_unchanged():
    for d in _old():
        r = GameRecord.from_dict(d)
        assert isinstance(r.shots[0], ShotRecord)
        assert json.loads(json.dumps(r.to_dict())) == d
    forfeit = GameRecord.from_dict(_old()[1]).forfeit
    assert forfeit.seat == "player_0" and forfeit.kind == "error" and forfeit.shot == 5


def test_played_game_round_trips():
    env = eight_ball_v0.env(noise=True)
    env.reset(seed=3, options={"layout": SMALL})
    raw = env.unwrapped
    record = GameRecord.start(3, ("a", "b"), ("solid", "stripe"), "classroom", True, raw.table_state)
    rng = np.random.default_rng(0)
    for agent in env.agent_iter(max_iter=6):
        _, _, term, trunc, _ = env.last()
        if term or trunc:
            break
        env.step(rng.uniform([0.5, 0, 0, -0.5, -0.5], [8, 360, 90, 0.5, 0.5]))
        record.add_shot(raw.last_outcome, 0.25)
    record.set_forfeit(1, "error", "boom")
    d = json.loads(json.dumps(record.to_dict()))
    assert GameRecord.from_dict(d) == record
    assert d["shots"][0]["requested"] == [float(v) for v in record.shots[0].requested.to_array()]
    assert d["forfeit"] == {"seat": "player_1", "reason": "boom", "kind": "error", "shot": len(record.shots)}
    assert record.end == "forfeit" and record.winner == "player_0"


def test_ruleset_extra_shot_keys_are_kept():
    d = _old()[0]
    d["shots"][0]["called_pocket"] = "lt"
    r = GameRecord.from_dict(d)
    assert r.shots[0].extra == {"called_pocket": "lt"}
    assert r.to_dict()["shots"][0]["called_pocket"] == "lt"


@pytest.mark.parametrize("edit, msg", [
    (lambda d: d.pop("initial"), "record: missing field 'initial'"),
    (lambda d: d.update(seed="x"), "record.seed"),
    (lambda d: d.update(shots={}), "record.shots: expected a list"),
    (lambda d: d["shots"][2].pop("action"), r"record.shots\[2\]: missing field 'action'"),
    (lambda d: d["shots"][1].update(action=[1, 2]), r"record.shots\[1\].action"),
    (lambda d: d["shots"][0].update(after={"cue": "up"}), r"record.shots\[0\].after"),
    (lambda d: d.update(forfeit={"seat": "player_0"}), "record.forfeit: missing field 'reason'"),
])
def test_malformed_records_name_the_field(edit, msg):
    d = copy.deepcopy(_old()[0])
    edit(d)
    with pytest.raises(ValueError, match=msg):
        GameRecord.from_dict(d)


def test_replay_reads_records_through_from_dict():
    d = _old()[2]
    data = replay_data(d)
    assert data["shots"][0]["requested"] == [9.0, 370.0, 0.0, 0.0, 0.0]
    assert data["game"]["forfeit"] is None and all(s["rest_error"] <= 1e-9 for s in data["shots"])
    d["shots"][0].pop("after")
    with pytest.raises(ValueError, match=r"record.shots\[0\]: missing field 'after'"):
        replay_data(d)


def test_standard_rules_shots_round_trip_with_placement_and_extra_keys():
    env = eight_ball_v0.env(rules="standard", noise=True)
    env.reset(seed=0)
    raw = env.unwrapped
    record = GameRecord.start(0, ("a", "b"), ("solid", "stripe"), "standard", True, raw.table_state)
    env.step({"shot": [8.0, 90.0, 0.0, 0.0, 0.0], "cue": (0.5, 0.3)})  # the break, from the kitchen
    shot = record.add_shot(raw.last_outcome)
    assert shot.action.cue == shot.requested.cue == (0.5, 0.3) and "break" in shot.extra
    d = json.loads(json.dumps(record.to_dict()))
    assert GameRecord.from_dict(d) == record
