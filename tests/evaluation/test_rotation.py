"""The course rotation: seats, groups and seeds of every game."""

from __future__ import annotations

import pytest
from arena_helpers import SERIAL, TINY

import evaluation
from evaluation import GameSettings
from pool_marl.config import GameConfig
from pool_marl.seeding import derive_seed
from evaluation.config import MatchConfig, PlayerSpec
from evaluation.schedule import rotation

# game -> (agent in seat A = player_0 = breaker, seat A's group); from classroom-rules.md
EXPECTED_8 = [(0, "solid"), (1, "solid"), (0, "stripe"), (1, "stripe")] * 2


def test_rotation_of_8_games():
    slots = rotation(7, 8)
    assert [(s.breaker, s.group) for s in slots] == EXPECTED_8
    assert [s.seed for s in slots] == [derive_seed(7, i) for i in range(8)]
    assert len({s.seed for s in slots}) == 8


def test_every_4_games_each_agent_breaks_trails_owns_each_group_twice():
    slots = rotation(1, 16)
    for k in range(0, 16, 4):
        block = slots[k:k + 4]
        for agent in (0, 1):
            breaks = sum(s.breaker == agent for s in block)
            solids = sum((s.group == "solid") == (s.breaker == agent) for s in block)
            assert breaks == 2 and solids == 2


def test_tasks_seat_the_players_as_the_rotation_says():
    a, b = PlayerSpec("random", label="A"), PlayerSpec("random", label="B")
    tasks = MatchConfig(players=(a, b), games=8, seed=3).tasks("m")
    seats = [(t.players[0].label, t.players[1].label, t.group) for t in tasks]
    assert seats == [("A", "B", "solid"), ("B", "A", "solid"), ("A", "B", "stripe"), ("B", "A", "stripe")] * 2


@pytest.mark.parametrize("games", [0, 3, 6, -4])
def test_games_must_be_a_positive_multiple_of_4(games):
    with pytest.raises(ValueError, match="multiple of 4"):
        rotation(0, games)


def test_played_records_follow_the_rotation():
    res = evaluation.play_match("random", "random", games=8, seed=11, runner=SERIAL, settings=GameSettings(GameConfig(layout=TINY)))
    for i, r in enumerate(res.records):
        breaker, group = EXPECTED_8[i]
        assert r.index == i and r.seed == derive_seed(11, i)
        assert r.players["player_0"] == ("random#1", "random#2")[breaker]
        assert r.groups == {"player_0": group, "player_1": "stripe" if group == "solid" else "solid"}
        assert r.shots[0].agent == "player_0"
