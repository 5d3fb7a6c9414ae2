"""Table state, rack reproducibility, and the physics bridge against raw pooltool."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import pooltool as pt
from pool_marl import Action, TableState, rack, simulate
from pool_marl.physics import MAX_EVENTS, build_system, read_events, simulate_system
from pool_marl.table_state import BALL_IDS, TABLE

_RACK_SCRIPT = "import json,numpy as np;from pool_marl import rack;print(json.dumps(rack(np.random.default_rng(11)).xy.tolist()))"


def test_rack_independent_of_hash_seed():
    # two fixed hash seeds in children, and this process's own (random unless set)
    outs = set()
    for hs in ("0", "12345"):
        env = {**os.environ, "PYTHONHASHSEED": hs}
        out = subprocess.run([sys.executable, "-c", _RACK_SCRIPT], env=env, capture_output=True, text=True, check=True)
        outs.add(out.stdout.strip())
    assert outs == {json.dumps(rack(np.random.default_rng(11)).xy.tolist())}


def test_rack_is_pooltools_eight_ball_rack():
    s = rack(np.random.default_rng(0))
    assert not s.pocketed.any() and s.shot_count == 0
    assert s.position("cue") == pytest.approx((0.6 * TABLE.w, 0.23 * TABLE.l), abs=1e-4)
    # the 8 sits in the middle of the third row (apex at 0.75 l)
    assert s.position("8")[0] == pytest.approx(TABLE.w / 2, abs=2e-3)
    d = np.linalg.norm(s.xy[:, None] - s.xy[None], axis=-1) + np.eye(16)
    assert d.min() >= 2 * pt.objects.BallParams.default().R


def test_state_is_immutable():
    s = rack(np.random.default_rng(0))
    with pytest.raises(ValueError):
        s.xy[0, 0] = 1.0
    with pytest.raises(AttributeError):
        s.shooter = 1


def test_layout_roundtrip():
    layout = {"cue": (0.5, 0.5), "3": (0.2, 1.0), "8": (0.7, 1.5)}
    s = TableState.from_layout(layout)
    assert s.to_layout() == layout and s.balls_on_table() == ("cue", "3", "8")


def _raw_pooltool(state, action):
    """The same shot, simulated from a System built the plain pooltool way."""
    balls = {b: pt.Ball.create(b, xy=state.position(b)) for b in state.balls_on_table()}
    system = pt.System(cue=pt.Cue(cue_ball_id="cue"), table=pt.Table.default(), balls=balls)
    system.cue.set_state(V0=action.V0, phi=action.phi, theta=action.theta, a=action.a, b=action.b)
    return pt.simulate(system, inplace=True, max_events=MAX_EVENTS)


@pytest.mark.stock_bits
@pytest.mark.parametrize("seed", range(3))
def test_bridge_matches_plain_pooltool(seed):
    rng = np.random.default_rng(seed)
    state = rack(rng)
    action = Action(float(rng.uniform(2, 7)), float(rng.uniform(0, 360)), 0.0, 0.1, -0.1)
    shot, system = simulate_system(state, action)
    ref = _raw_pooltool(state, action)
    assert [(e.event_type, e.ids, e.time) for e in system.events] == [(e.event_type, e.ids, e.time) for e in ref.events]
    ref_shot = read_events(state, action, ref, MAX_EVENTS)
    assert shot.final == ref_shot.final and shot.pocketed == ref_shot.pocketed
    assert shot.first_contact == ref_shot.first_contact and shot.cushions == ref_shot.cushions


def test_simulate_does_not_mutate_state_and_reads_events():
    state = TableState.from_layout({"cue": (0.7, TABLE.l / 2), "1": (0.3, TABLE.l / 2)})
    before = state.xy.copy()
    shot = simulate(state, Action(2.0, 180.0))
    assert np.array_equal(state.xy, before)
    assert shot.first_contact == "1" and shot.pocketed_ids == ("1",) and shot.pocketed[0][1] == "lc"
    assert shot.final.pocketed[BALL_IDS.index("1")] and not shot.capped


def test_event_cap_is_deterministic_and_exact():
    state = rack(np.random.default_rng(2))
    a = simulate(state, Action(8.0, 90.0), max_events=30)
    b = simulate(state, Action(8.0, 90.0), max_events=30)
    assert a.capped and a.n_events == 32 and a.final == b.final
    full = simulate(state, Action(8.0, 90.0), max_events=0)
    k = full.n_events
    assert not full.capped and k > 32
    just = simulate(state, Action(8.0, 90.0), max_events=k - 1)
    assert not just.capped and just.final == full.final and just.cushions == full.cushions
    assert simulate(state, Action(8.0, 90.0), max_events=k - 2).capped


def test_a_ball_pocketed_before_the_cap_stays_pocketed():
    """pooltool's cap sets every ball stationary, a pocketed one too (at the pocket's
    centre, off the cloth): the shot still reports it pocketed."""
    state, action = rack(np.random.default_rng(5)), Action(8.0, 90.0)
    full, system = simulate_system(state, action, max_events=0)
    assert full.pocketed
    before = [e.event_type for e in system.events].index(pt.EventType.BALL_POCKET)
    shot = simulate(state, action, max_events=before)
    assert shot.capped and shot.pocketed_ids == full.pocketed_ids[:1]
    assert shot.final.pocketed[BALL_IDS.index(full.pocketed_ids[0])]


def test_pooltool_error_is_reported_not_raised(monkeypatch):
    import pool_marl.physics as physics

    def boom(*args, **kwargs):
        raise RuntimeError("solver diverged")

    monkeypatch.setattr(physics, "run_pooltool", boom)
    state = TableState.from_layout({"cue": (0.5, 0.5), "1": (0.5, 1.0)})
    shot = simulate(state, Action(2.0, 90.0))
    assert shot.error == "RuntimeError: solver diverged" and shot.final == state


def test_build_system_shares_no_mutable_table_state():
    state = TableState.from_layout({"cue": (0.7, TABLE.l / 2), "1": (0.3, TABLE.l / 2)})
    s1 = build_system(state, Action(2.0, 180.0))
    pt.simulate(s1, inplace=True)
    s2 = build_system(state)
    assert all(not p.contains for p in s2.table.pockets.values())
    assert s1.table.cushion_segments is s2.table.cushion_segments  # immutable, shared
