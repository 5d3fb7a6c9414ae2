"""The shot path's small arithmetic (noise, clipping, table states) against the plain
numpy / attrs forms it replaces, bit for bit."""

from __future__ import annotations

import attrs
import numpy as np
import pytest

from pool_marl import NoiseModel, TableState, get_ruleset, rack
from pool_marl.action import HIGH, LOW, clip
from pool_marl.table_state import R, BallInHand, Group


def _bits(a):
    return np.asarray(a, dtype=np.float64).view(np.int64)


@pytest.mark.parametrize("spec", [True, 2.5, {"theta": 0.0, "a": 0.0}])
def test_noise_draws_are_numpys_normal(spec):
    model = NoiseModel.from_spec(spec)
    base = np.random.default_rng(4).uniform(LOW - 1, HIGH + 1, (2000, 5))
    base[::5, 3:] = -0.0  # signed zeros stay as numpy's normal leaves them
    r1, r2 = np.random.default_rng(3), np.random.default_rng(3)
    for a in base:
        noisy = a + r2.normal(0.0, model.sigma)
        want = np.clip(noisy, LOW, HIGH)
        want[1] = np.mod(noisy[1], 360.0)
        assert np.array_equal(_bits(model.apply(a, r1)), _bits(want))
    assert r1.random() == r2.random()  # the same draws consumed


def test_clip_is_numpys_clip_and_mod():
    rng = np.random.default_rng(5)
    xs = np.concatenate([rng.uniform(-800, 800, (5000, 5)), np.full((3, 5), -0.0), [[0.5, 360.0, 90, 0.5, 0.5]],
                         [[0.0, -1e-20, -1.0, -0.6, 0.6]], [[9.0, 720.0, 91.0, 1e-300, -1e-300]]])
    for a in xs:
        want = np.clip(a, LOW, HIGH)
        want[1] = float(np.mod(a[1], 360.0))
        assert np.array_equal(_bits(clip(a)), _bits(want))


def test_replace_is_evolve_without_copies():
    s = rack(np.random.default_rng(1))
    xy, pk = s.xy.copy(), s.pocketed.copy()
    xy[0], pk[3] = (0.5, 0.4), True
    kw = dict(xy=xy, pocketed=pk, shooter=1, groups=(None, None), shot_count=7, ball_in_hand="kitchen", break_shot=True)
    new = s.replace(**kw)
    assert new == attrs.evolve(s, **kw) and new.ball_in_hand is BallInHand.KITCHEN
    assert new.xy is xy and not xy.flags.writeable and not new.pocketed.flags.writeable
    lists = s.replace(xy=xy.tolist(), pocketed=pk.astype(int))  # other types go through the converters
    assert lists == new.replace(shooter=0, groups=(Group.SOLID, Group.STRIPE), shot_count=0, ball_in_hand=None,
                                break_shot=False) and lists.pocketed.dtype == bool
    assert s.replace(shooter=1).xy is s.xy and isinstance(s.replace(), TableState)
    named = s.replace(rules="standard", shooter=1)
    for f in attrs.fields(TableState):  # every field copied (replace names them one by one)
        assert getattr(named, f.name) is getattr(attrs.evolve(s, rules="standard", shooter=1), f.name) or f.name in (
            "xy", "pocketed") and getattr(named, f.name) is getattr(s, f.name), f.name
    with pytest.raises(TypeError, match="unknown fields"):
        s.replace(shoter=1)


def test_placement_check_is_the_plain_distance_test():
    """The cheap per-axis test in front of the distance test changes no answer, even a
    hair either side of touching."""
    rules = get_ruleset("standard")
    rng = np.random.default_rng(7)
    n_touch = n_free = 0
    for k in range(300):
        s = rack(np.random.default_rng(k)).replace(ball_in_hand=BallInHand.ANYWHERE, break_shot=False)
        on = [i for i in range(1, 16) if not s.pocketed[i]]
        c = s.xy[on[k % len(on)]]
        ang = rng.uniform(0, 2 * np.pi)
        r = 2 * R * (1 + rng.choice([-1e-12, 0.0, 1e-12, 1e-3, -1e-3]))
        p = (float(c[0] + r * np.cos(ang)), float(c[1] + r * np.sin(ang)))
        d = np.hypot(s.xy[on, 0] - p[0], s.xy[on, 1] - p[1])
        problem = rules.placement_problem(s, p)
        if problem is None or "touches" in problem:
            assert (problem is not None) == bool(d.min() <= 2 * R), (k, p)
            n_touch += problem is not None
            n_free += problem is None
    assert n_touch > 50 and n_free > 20
