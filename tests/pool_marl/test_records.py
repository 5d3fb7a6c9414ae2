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
        assert json.loads(json.dumps(r.to_dict())) == {"schema_version": 1, **d}  # version-less is version 1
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


def _set(path: str, value):
    """An edit setting ``path`` (``a.b[2].c``) of a record to ``value``."""
    def edit(d):
        keys = [int(k) if k.isdigit() else k for k in path.replace("[", ".").replace("]", "").split(".")]
        for k in keys[:-1]:
            d = d[k]
        d[keys[-1]] = value
    return edit


def _forfeit_won_by_the_forfeiter(d):
    d.update(forfeit={"seat": "player_0", "reason": "boom", "kind": "error", "shot": 0}, end="forfeit",
             winner="player_0")


HOSTILE = {
    # a hostile record: (edit, the field the one-line error names)
    "seed 1e400": (_set("seed", json.loads("1e400")), "record.seed: expected an integer, got inf"),
    "seed null": (_set("seed", None), "record.seed: expected an integer, got None"),
    "seed -5": (_set("seed", -5), "record.seed: expected a seed"),
    "seed 10**30": (_set("seed", 10**30), "record.seed: expected a seed"),
    "seed true": (_set("seed", True), "record.seed: expected an integer"),
    "winner not a seat": (_set("winner", "player_2"), "record.winner: expected one of"),
    "winner a number": (_set("winner", 1), "record.winner: expected one of"),
    "shots 5": (_set("shots", 5), "record.shots: expected a list, got 5"),
    "a shot that is 42": (_set("shots[0]", 42), r"record.shots\[0\]: expected an object"),
    "players without a seat": (_set("players", {"player_0": "a"}), "record.players: expected the seats"),
    "players null": (_set("players", None), "record.players: expected an object"),
    "a label that is a list": (_set("players.player_1", ["x"]), "record.players: expected a string"),
    "noise a string": (_set("noise", "false"), "record.noise: expected true or false"),
    "unknown rules": (_set("rules", "snooker"), "record.rules: expected one of"),
    "both groups solid": (_set("groups.player_1", "solid"), "record.groups: both seats own 'solid'"),
    "end unknown": (_set("end", "bored"), "record.end: expected one of"),
    "winner without an end": (lambda d: d.update(winner="player_0", end=None), "without an end"),
    "forfeit won by the forfeiter": (_forfeit_won_by_the_forfeiter, "the winner is the other seat"),
    "end forfeit without a forfeit": (lambda d: d.update(end="forfeit", forfeit=None), "without a forfeit"),
    "forfeit kind unknown": (_set("forfeit", {"seat": "player_1", "reason": "x", "kind": "tired", "shot": 0}),
                             "record.forfeit.kind"),
    "shooter 2": (_set("shots[1].shooter", 2), r"record.shots\[1\].shooter: expected one of \[0, 1\]"),
    "agent not the shooter": (_set("shots[0].agent", "player_1"), r"record.shots\[0\]: agent 'player_1'"),
    "shot winner 7": (_set("shots[0].winner", 7), r"record.shots\[0\].winner"),
    "shot_count 1e400": (_set("shots[0].shot_count", json.loads("1e400")), r"record.shots\[0\].shot_count"),
    "n_events -1": (_set("shots[0].n_events", -1), r"record.shots\[0\].n_events: expected a count"),
    "decision_time negative": (_set("shots[0].decision_time", -1.0), r"record.shots\[0\].decision_time"),
    "decision_time a string": (_set("shots[0].decision_time", "fast"), r"record.shots\[0\].decision_time"),
    "fouls a string": (_set("shots[0].fouls", "scratch"), r"record.shots\[0\].fouls: expected a list"),
    "keeps_turn a string": (_set("shots[0].keeps_turn", "no"), r"record.shots\[0\].keeps_turn"),
    "a position nan": (_set("initial.cue", [float("nan"), 0.5]), "record.initial: ball 'cue': expected a finite"),
    "groups after a shot garbled": (_set("shots[0].groups", "solid"), r"record.shots\[0\].groups"),
    "placed not a point": (_set("shots[0].placed", [0.5]), r"record.shots\[0\].placed: expected \[x, y\]"),
    "placed off the numbers": (_set("shots[0].placed", ["a", 0.2]), r"record.shots\[0\].placed: expected a finite"),
    "called a number": (_set("shots[0].called", 3), r"record.shots\[0\].called: expected a string"),
    "meta a list": (_set("meta", [1]), "record.meta: expected an object"),
    "a newer schema": (_set("schema_version", 2), "record: schema_version 2"),
}


@pytest.mark.parametrize("case", sorted(HOSTILE))
def test_hostile_records_are_one_error_naming_the_field(case):
    edit, msg = HOSTILE[case]
    d = copy.deepcopy(_old()[0])
    edit(d)
    with pytest.raises(ValueError, match=msg) as e:
        GameRecord.from_dict(d)
    assert "\n" not in str(e.value)


def test_a_record_that_is_not_an_object_is_one_error():
    for v in (42, [1], "x", None):
        with pytest.raises(ValueError, match="record: expected an object"):
            GameRecord.from_dict(v)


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


def test_a_ruleset_s_shot_keys_read_as_typed_properties():
    d = copy.deepcopy(_old()[0])
    classroom = GameRecord.from_dict(d).shots[0]
    assert (classroom.was_break, classroom.placed, classroom.called, classroom.groups_after) == (None,) * 4
    d["shots"][0].update({"break": False, "placed": [0.5, 0.3], "called": "rc", "groups": ["solid", None]})
    shot = GameRecord.from_dict(d).shots[0]
    assert (shot.was_break, shot.placed, shot.called, shot.groups_after) == (False, (0.5, 0.3), "rc", ("solid", None))


def test_only_the_records_module_reads_a_shots_extra_keys():
    """Statistics, reports and replays read the typed properties; the key names of a
    ruleset's shot info live in pool_marl/records.py alone."""
    import re

    root = Path(__file__).resolve().parents[2]
    readers = [f"{p.relative_to(root)}:{n}" for pkg in ("pool_marl", "agents", "evaluation", "training")
               for p in sorted((root / pkg).rglob("*.py")) if p.name != "records.py" or p.parent.name != "pool_marl"
               for n, line in enumerate(p.read_text().splitlines(), 1) if re.search(r"\.extra\b(?!_)", line)]
    assert not readers, readers
