"""The compiled ball-cushion resolver (``pool_marl.engine.cushion``) against stock
pooltool 0.6.0's Stronge compliant resolvers, bit for bit.

Inputs: every linear and circular cushion event of stock simulations of the shot sets
(breaks, random and 3-ball layouts, clusters, jaws, noise on and off; ``-m slow`` adds
the tables of random games), captured by wrapping the resolvers; adversarial balls on
the cushions (grazing, heavy spin, airborne, nearly still, leaving the cushion, other
ball parameters and omega ratios); corner cases (NaN, infinite, subnormal); the 1-D
solve alone over wide ranges; the compiled toms748 against scipy's on arbitrary
brackets. Every result must be stock's to the bit (states as bytes, so even the sign of
a zero), and the compiled resolver must report ``FALLBACK`` exactly where stock raises.
Stock's results are computed in the same run, never stored. Two assumptions about this
machine are checked on their own (``np.dot``'s summation order, Python's ``x**2`` being
libm's ``pow``), and ``-m slow`` compares a build for numba's generic x86-64 target with
the host's.
"""

from __future__ import annotations

import collections
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import scipy.optimize
from pool_marl.engine import cushion, jit

from benchmarks import cushion_cases as cc
from test_portable import other_cpu_env  # the other build: generic x86-64, reduced numpy dispatch

ROOT = Path(__file__).resolve().parents[2]
_CHILD = """
import sys, numpy as np
from benchmarks import cushion_cases as cc
d = np.load(sys.argv[1])
out, codes = cc.resolve_arrays(*(d[k] for k in ("linear", "rvw", "s", "P", "G", "omega")))
np.savez(sys.argv[2], out=out, codes=codes)
"""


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


@pytest.mark.stock_bits
def test_cushion_events_of_real_shots(root_calls):
    cases = cc.real(n_breaks=1, n_layouts=4, n_clusters=3, n_jaws=5, n_games=0, seed=3)
    seen = check(cases)
    assert seen["linear"] >= 40 and seen["circular"] >= 3, seen
    assert seen["resolved"] == len(cases), seen  # a real cushion event never fails in stock
    # the root finder ran (stock's side of the comparison, in both of its uses)
    assert root_calls["slip_time_for_stick"] and root_calls["slip_time_for_initial_stick"], root_calls


@pytest.mark.stock_bits
def test_adversarial_balls(root_calls):
    seen = check(cc.adversarial(1000, seed=0))
    assert seen["resolved"] > 500 and seen["raised"] > 100, seen
    assert root_calls["slip_time_for_stick"] > 30 and root_calls["slip_time_for_initial_stick"] > 10, root_calls


@pytest.mark.stock_bits
def test_corner_cases():
    seen = check(cc.edge_cases())
    assert seen["resolved"] >= 6 and seen["raised"] >= 6, seen


def test_one_dimensional_solve():
    raised = check_1d(cc.collisions_1d(2000, seed=0))
    assert 0 < raised < 400  # some borders fail stock's own assertions (and fall back)


def check_roots(problems) -> int:
    """Assert toms748 compiled finds scipy's root to the bit (or fails where scipy
    raises); the number of roots found."""
    found = 0
    for k, problem in enumerate(problems):
        want, got = cc.stock_root(problem), cc.compiled_root(problem)
        assert cc.raised(want) == cc.raised(got), f"problem {k} {problem}: scipy {want}, compiled {got}"
        if not cc.raised(want):
            assert np.float64(want[0]).tobytes() == np.float64(got[0]).tobytes(), f"problem {k} {problem}"
            found += 1
    return found


def test_root_finder_against_scipy():
    """The slip-time functions' roots, found by the compiled toms748 and by scipy's,
    with arbitrary parameters and brackets (stock's own brackets: in the tests above)."""
    assert check_roots(cc.brackets(800, seed=0)) > 500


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
    assert all(jit.square(x) == x**2 for x in differ)
    assert all(jit.square(np.float64(x)) == np.float64(x) ** 2 for x in differ)


@pytest.mark.stock_bits
def test_dot_products_sum_as_blas_does():
    """``np.dot`` of 3-vectors (stock's, numpy's BLAS) sums from a zero, first to last:
    ``_dot`` assumes it. Where this fails, this machine's OpenBLAS kernel sums otherwise
    and stock differs from the compiled resolver in the last bits of some dot products."""
    rng = np.random.default_rng(0)
    xs = rng.standard_normal((20000, 3)) * 10.0 ** rng.uniform(-5, 5, (20000, 1))
    ys = rng.standard_normal((20000, 3))
    xs[:50], ys[:50] = -0.0, 1.0  # a zero sum's sign
    assert all(jit.dot(x, y).hex() == np.dot(x, y).hex() for x, y in zip(xs, ys))
    assert any(jit.dot(x, y) != x[0] * y[0] + (x[1] * y[1] + x[2] * y[2]) for x, y in zip(xs, ys))


@pytest.mark.stock_bits
@pytest.mark.slow
def test_five_thousand_cushion_events_of_real_shots():
    cases = cc.real(n_breaks=50, n_layouts=160, n_clusters=80, n_jaws=120, n_games=6, seed=11)
    assert len(cases) >= 5000, len(cases)
    seen = check(cases)
    assert seen["circular"] >= 200, seen


@pytest.mark.stock_bits
@pytest.mark.slow
def test_many_adversarial_balls_and_collisions():
    seen = check(cc.adversarial(30000, seed=1))
    assert seen["resolved"] > 15000, seen
    check_1d(cc.collisions_1d(60000, seed=1))
    assert check_roots(cc.brackets(20000, seed=1)) > 15000


@pytest.mark.stock_bits
@pytest.mark.slow
def test_the_same_floats_when_built_for_another_cpu(tmp_path):
    """The compiled resolvers give the same bytes built for numba's generic x86-64 target
    as for this host (or the other way round), on cases where they equal stock here.
    Slow: the other build compiles from scratch the first time."""
    cases = cc.real(n_breaks=1, n_layouts=4, n_clusters=3, n_jaws=5, n_games=0, seed=3) + cc.adversarial(2000, seed=4)
    arrays = cc.as_arrays(cases)
    here, codes = cc.resolve_arrays(*arrays)
    for k, case in enumerate(cases):  # what is compared is stock's result
        want = cc.stock(case)
        assert cc.same(want, ("raised",) if codes[k] else (here[k], want[1])), k
    np.savez(tmp_path / "in.npz", **dict(zip(("linear", "rvw", "s", "P", "G", "omega"), arrays)))
    subprocess.run([sys.executable, "-c", _CHILD, str(tmp_path / "in.npz"), str(tmp_path / "out.npz")],
                   cwd=ROOT, env=other_cpu_env(), check=True, timeout=900)
    there = np.load(tmp_path / "out.npz")
    assert there["codes"].tobytes() == codes.tobytes()
    ok = codes == cushion.OK
    assert ok.sum() > 1000 and there["out"][ok].tobytes() == here[ok].tobytes()
