"""The compiled ball-cushion resolver (``pool_marl.engine.cushion``) against stock
pooltool 0.6.0's Stronge compliant resolvers, bit for bit.

Inputs: every linear and circular cushion event of stock simulations of the shot sets
(breaks, random and 3-ball layouts, clusters, jaws, noise on and off; ``-m slow`` adds
the tables of random games), captured by wrapping the resolvers; adversarial balls on
the cushions (grazing, heavy spin, airborne, nearly still, leaving the cushion, other
ball parameters and omega ratios); and the 1-D solve alone over wide ranges. Every
result must be stock's to the bit (states as bytes, so even the sign of a zero), and
the compiled resolver must report ``FALLBACK`` exactly where stock raises. Stock's
results are computed in the same run, never stored.
"""

from __future__ import annotations

import collections
import warnings

import numpy as np
import pytest

import scipy.optimize
from pool_marl.engine import cushion

from benchmarks import cushion_cases as cc


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():  # stock's numpy divides by zero on some adversarial balls
        warnings.simplefilter("ignore", RuntimeWarning)
        yield


@pytest.fixture
def root_calls(monkeypatch):
    """How often stock's 1-D solve called ``toms748``, by caller."""
    calls = collections.Counter()
    original = scipy.optimize.toms748

    def counted(f, a, b, *args, **kwargs):
        import sys

        calls[sys._getframe(1).f_code.co_name] += 1
        return original(f, a, b, *args, **kwargs)

    monkeypatch.setattr(scipy.optimize, "toms748", counted)
    return calls


def check(cases) -> collections.Counter:
    """Assert every case resolved alike; count the kinds of case."""
    seen = collections.Counter()
    for k, case in enumerate(cases):
        want, got = cc.stock(case), cc.compiled(case)
        assert cc.same(want, got), f"case {k} ({'linear' if case.linear else 'circular'}, s={case.s}, " \
                                   f"rvw={case.rvw.tolist()}): stock {want}, compiled {got}"
        seen["linear" if case.linear else "circular"] += 1
        seen["raised" if cc.raised(want) else "resolved"] += 1
    return seen


def check_1d(collisions) -> int:
    raised = 0
    for k, args in enumerate(collisions):
        want, got = cc.stock_1d(args), cc.compiled_1d(args)
        assert cc.same(want, got), f"collision {k} {args}: stock {want}, compiled {got}"
        raised += cc.raised(want)
    return raised


def test_cushion_events_of_real_shots(root_calls):
    cases = cc.real(n_breaks=2, n_layouts=4, n_clusters=3, n_jaws=5, n_games=0, seed=3)
    seen = check(cases)
    assert seen["linear"] >= 40 and seen["circular"] >= 3, seen
    assert seen["resolved"] == len(cases), seen  # a real cushion event never fails in stock
    # the root finder ran (stock's side of the comparison, in both of its uses)
    assert root_calls["slip_time_for_stick"] and root_calls["slip_time_for_initial_stick"], root_calls


def test_adversarial_balls(root_calls):
    seen = check(cc.adversarial(1500, seed=0))
    assert seen["resolved"] > 700 and seen["raised"] > 100, seen
    assert root_calls["slip_time_for_stick"] > 50 and root_calls["slip_time_for_initial_stick"] > 20, root_calls


def test_one_dimensional_solve():
    raised = check_1d(cc.collisions_1d(3000, seed=0))
    assert 0 < raised < 600  # some borders fail stock's own assertions (and fall back)


def test_the_input_is_untouched_and_the_state_is_sliding():
    case = cc.adversarial(1, seed=2)[0]
    before = case.rvw.copy()
    rvw, s, code = cushion.resolve_linear(*cc.compiled_args(case)) if case.linear else \
        cushion.resolve_circular(*cc.compiled_args(case))
    assert code == cushion.OK and s == 2  # pooltool's sliding
    assert rvw is not case.rvw and case.rvw.tobytes() == before.tobytes()


def test_squares_are_libm_pow_not_a_product():
    """Python's and numpy's scalar ``x**2`` is libm's ``pow``, not ``x*x``: they differ
    in the last bit now and then, and make_kiss on a circular cushion squares."""
    xs = np.random.default_rng(0).standard_normal(20000) * 3.0
    differ = [x for x in xs.tolist() if x**2 != x * x]
    assert differ  # else the test shows nothing on this machine
    assert all(cushion._squared(x) == x**2 for x in differ)
    assert all(cushion._squared(np.float64(x)) == np.float64(x) ** 2 for x in differ)


@pytest.mark.slow
def test_five_thousand_cushion_events_of_real_shots():
    cases = cc.real(n_breaks=40, n_layouts=120, n_clusters=60, n_jaws=100, n_games=4, seed=11)
    assert len(cases) >= 5000, len(cases)
    seen = check(cases)
    assert seen["circular"] >= 200, seen


@pytest.mark.slow
def test_many_adversarial_balls_and_collisions():
    seen = check(cc.adversarial(30000, seed=1))
    assert seen["resolved"] > 15000, seen
    check_1d(cc.collisions_1d(60000, seed=1))
