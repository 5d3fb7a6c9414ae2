"""The planners' look-ahead goes through the batch call: the same decisions (and the
same generator state after them) on one thread, two threads, and with the batch call
replaced by the one-shot-at-a-time loop."""

from __future__ import annotations

import numpy as np
import pytest

import agents
import pool_marl.batch as batch
from pool_marl import TableState, encode_observation, rack, simulate_and_judge
from pool_marl.rules.classroom import groups_for
from pool_marl.table_state import Group
from tests.agents.conftest import EIGHT_HANGER, MID_GAME, STRAIGHT_IN

FAST = {"basic_pro": {"n_sims": 12, "n_candidates": 8},
        "new": {"n_candidates": 8, "n_robust": 3, "n_local": 2},
        "champion": {"budget": 60.0, "n_ideas": 4, "n_keep": 6}}


def positions(rules: str) -> list[np.ndarray]:
    """Observations of a few tables under ``rules``: mid-game, an easy pot, a hanging 8,
    the rack (the break), and under the standard rules ball in hand."""
    extended = rules == "standard"
    states = [TableState.from_layout(layout, groups=groups_for("solid"), rules=rules)
              for layout in (MID_GAME, STRAIGHT_IN, EIGHT_HANGER)]
    states.append(rack(np.random.default_rng(3), groups=groups_for("stripe")).replace(rules=rules))
    if extended:
        s = TableState.from_layout(MID_GAME, groups=(Group.SOLID, Group.STRIPE), ball_in_hand="anywhere",
                                   rules=rules)
        states.append(s.with_balls(np.where(np.arange(16)[:, None] == 0, 0.0, s.xy),
                                   s.pocketed | (np.arange(16) == 0)))
    return [encode_observation(s, s.shooter, extended=extended) for s in states]


def decisions(name: str, rules: str, threads: int | None):
    player = agents.make(name, seed=5, rules=rules, threads=threads, **FAST[name])
    out = []
    for obs in positions(rules):
        a = player.act(obs)
        out.append(repr(a) if not isinstance(a, np.ndarray) else a.tolist())
    return out, player.rng.bit_generator.state


def one_at_a_time(states, actions, *, rules=None, rng=None, noise=None, max_events, threads=None):
    """The batch call as the loop the players ran before it."""
    n = len(actions)
    states = states if isinstance(states, list) else [states] * n
    rngs = rng if isinstance(rng, list) else [rng] * n
    noises = noise if isinstance(noise, list) else [noise] * n
    return [simulate_and_judge(s, a, rules=rules, rng=r, noise=z, max_events=max_events)
            for s, a, r, z in zip(states, actions, rngs, noises)]


@pytest.mark.parametrize("rules", ["classroom", "standard"])
@pytest.mark.parametrize("name", sorted(FAST))
def test_decisions_identical_on_any_thread_count_and_serially(name, rules, monkeypatch):
    two = decisions(name, rules, 2)
    assert decisions(name, rules, 1) == two
    monkeypatch.setattr(batch, "simulate_batch", one_at_a_time)
    assert decisions(name, rules, 2) == two
