"""A policy that crashes, stalls or returns garbage loses that game; the match goes on."""

from __future__ import annotations

import time

import pytest
from arena_helpers import SERIAL, SMALL, SMALL_SETTINGS, Crasher, Sleeper

import agents
import evaluation
from evaluation import GameSettings, Runner
from agents.random_agent import RandomAgent
from evaluation.game import play_game
from pool_marl.config import GameConfig


def test_crashing_policy_forfeits_and_the_match_completes(tmp_path):
    res = evaluation.play_match("arena_helpers:Crasher", "random", games=4, seed=2, runner=SERIAL, out=tmp_path,
                                settings=SMALL_SETTINGS)
    assert len(res.records) == 4
    for r in res.records:
        assert r.end == "forfeit" and r.forfeit.kind == "error"
        assert r.players[r.forfeit.seat] == "arena_helpers:Crasher"
        assert "boom" in r.forfeit.reason and r.winner != r.forfeit.seat
    crasher, rnd = res.stats.agents
    assert crasher.overall.losses == 4 and rnd.overall.wins == 4
    assert crasher.forfeits == {"error": 4} and res.stats.ends == {"forfeit": 4}
    assert "Forfeit reasons" in (tmp_path / "summary.md").read_text()


def test_stalling_policy_forfeits_on_timeout():
    t0 = time.monotonic()
    r = play_game((Sleeper(seconds=30), agents.make("random")), 4, GameSettings(GameConfig(layout=SMALL), decision_timeout=0.5))
    assert time.monotonic() - t0 < 10  # the 30 s stall was cut
    assert r.end == "forfeit" and r.winner == "player_1"
    assert r.forfeit.seat == "player_0" and r.forfeit.kind == "timeout"
    assert "0.5 s limit" in r.forfeit.reason
    assert sum(s.agent == "player_0" for s in r.shots) == 1 and r.forfeit.shot == len(r.shots)


def test_stalling_policy_forfeits_in_worker_processes():
    t0 = time.monotonic()
    res = evaluation.play_match("arena_helpers:Sleeper", "random", games=4, seed=8, runner=Runner(workers=2),
                                settings=GameSettings(GameConfig(layout=SMALL), decision_timeout=0.5))
    assert time.monotonic() - t0 < 60
    sleeper = res.stats.agents[0]
    assert sleeper.forfeits.get("timeout", 0) >= 1
    assert all(r.forfeit.kind == "timeout" for r in res.records if r.forfeit)


def test_late_decision_forfeits_even_without_an_alarm():
    # Outside the main thread no SIGALRM is possible: the time is checked afterwards.
    import threading

    out = {}
    th = threading.Thread(target=lambda: out.update(r=play_game(
        (Sleeper(seconds=0.3), agents.make("random")), 4, GameSettings(GameConfig(layout=SMALL), decision_timeout=0.1))))
    th.start()
    th.join(30)
    assert out["r"].forfeit.kind == "timeout"


@pytest.mark.parametrize("spec,kind", [("arena_helpers:NaNPlayer", "invalid_action")])
def test_invalid_action_forfeits(spec, kind):
    r = play_game((agents.make(spec), agents.make("random")), 1, SMALL_SETTINGS)
    assert r.end == "forfeit" and r.forfeit.kind == kind and r.shots == [] and r.winner == "player_1"
    assert "V0" in r.forfeit.reason


def test_crash_at_a_later_decision_keeps_earlier_shots():
    r = play_game((Crasher(crash_at=2), agents.make("random")), 6, SMALL_SETTINGS)
    assert r.forfeit.seat == "player_0"
    assert sum(s.agent == "player_0" for s in r.shots) == 2 and r.forfeit.shot == len(r.shots)


def test_policy_whose_reset_raises_forfeits():
    class BadReset(RandomAgent):
        def reset(self, seed=None):
            if seed is not None:
                raise OSError("no model file")
            super().reset(seed)

    r = play_game((agents.make("random"), BadReset()), 2, SMALL_SETTINGS)
    assert r.forfeit.seat == "player_1" and r.forfeit.reason.startswith("reset: OSError")
    assert r.winner == "player_0" and r.shots == []
