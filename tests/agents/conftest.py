"""Small layouts and helpers for the agent tests (few balls, so simulations are fast)."""

from __future__ import annotations

import numpy as np
import pytest

from pool_marl import TABLE, TableState, encode_observation, rack, simulate_and_judge
from pool_marl.action import HIGH, LOW
from pool_marl.rules.classroom import groups_for

W, L = TABLE.w, TABLE.l

STRAIGHT_IN = {"cue": (W / 2, L / 2), "1": (W - 0.25, L / 2), "8": (0.2, 1.7), "9": (0.3, 0.3)}
"""Cue ball, ball 1 and the right-centre pocket in one line; the 8 and a stripe far off."""

EARLY_EIGHT = {"cue": (W / 2, L / 2), "1": (W - 0.25, L / 2), "8": (W - 0.08, L / 2), "9": (0.3, 0.3)}
"""The 8 sits between ball 1 and the right-centre pocket: the obvious straight shot at 1
(phi 0) knocks the 8 in and loses at once."""

EIGHT_HANGER = {
    "cue": (0.45, 0.55),
    "8": (0.06, 0.06),
    "1": (0.7, 1.4),
    "10": (0.2, 1.2),
}
"""The 8 hangs over the bottom-left pocket on an easy line from the cue ball."""

MID_GAME = {
    "cue": (0.5, 0.9),
    "2": (0.3, 1.4),
    "5": (0.75, 0.5),
    "8": (0.5, 1.3),
    "11": (0.2, 0.4),
    "13": (0.8, 1.7),
}
"""A mid-game table: two solids, two stripes, the 8."""


def state_of(layout, group="solid", shooter=0) -> TableState:
    return TableState.from_layout(layout, groups=groups_for(group), shooter=shooter)


def obs_of(layout, group="solid") -> np.ndarray:
    return encode_observation(state_of(layout, group), 0)


def rack_obs(seed=0) -> np.ndarray:
    return encode_observation(rack(np.random.default_rng(seed)), 0)


def in_bounds(action) -> bool:
    a = np.asarray(action, dtype=float)
    return a.shape == (5,) and bool(np.all(a >= LOW) and np.all(a[[0, 2, 3, 4]] <= HIGH[[0, 2, 3, 4]]) and a[1] < 360)


def outcome(layout, action, group="solid"):
    """The noise-free judged outcome of ``action`` from ``layout``."""
    return simulate_and_judge(state_of(layout, group), action, rules="classroom")


@pytest.fixture
def straight_obs():
    return obs_of(STRAIGHT_IN)


def straight_in_pots(make_agent, seeds=range(5)) -> int:
    """How many seeded agents pot ball 1 cleanly from :data:`STRAIGHT_IN` (noise off)."""
    potted = 0
    for seed in seeds:
        o = outcome(STRAIGHT_IN, make_agent(seed).act(obs_of(STRAIGHT_IN)))
        potted += o.own_pocketed == ("1",) and not o.fouls
    return potted


def assert_repeats_and_leaves_obs(make_agent, obs, seed=3) -> None:
    """Same seed (fresh or by ``reset``), same decision; the observation is untouched."""
    before = obs.copy()
    a1 = make_agent(seed).act(obs)
    agent = make_agent(seed + 1)
    agent.reset(seed)
    np.testing.assert_array_equal(a1, agent.act(obs))
    np.testing.assert_array_equal(obs, before)
