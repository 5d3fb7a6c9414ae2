"""The match SPRT's mathematics: the pentanomial LLR, its bounds, pairing, error rates."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize

from benchmarks.sprt_error_rates import pair_probs, simulate
from evaluation.sprt import SCORES, Sprt, expected_score, llr, pair_counts


def test_bounds_are_walds():
    lower, upper = Sprt(0, 100, alpha=0.05, beta=0.1).bounds
    assert lower == pytest.approx(math.log(0.1 / 0.95)) and upper == pytest.approx(math.log(0.9 / 0.05))
    assert Sprt(0, 100).bounds == pytest.approx((-math.log(19), math.log(19)))


@pytest.mark.parametrize("bad", [(100, 0), (0, 0), (0, math.inf)])
def test_hypotheses_must_be_ordered(bad):
    with pytest.raises(ValueError, match="elo0 < elo1"):
        Sprt(*bad)


@pytest.mark.parametrize("text", ["0", "a,b", "0,100,200", ""])
def test_parse_refuses_garbage_in_one_line(text):
    with pytest.raises(ValueError, match="sprt: expected elo0,elo1"):
        Sprt.from_text(text)


@pytest.mark.parametrize("alpha", [0, 0.5, -0.1, float("nan")])
def test_error_rates_must_be_in_range(alpha):
    with pytest.raises(ValueError, match="alpha"):
        Sprt(0, 100, alpha=alpha)


def test_llr_is_the_constrained_likelihood_ratio():
    """Against a direct maximisation of the likelihood under each hypothesis' mean."""
    counts = np.array([3, 10, 20, 30, 15])
    p = counts / counts.sum()

    def best(s: float) -> float:  # max of sum n log q over distributions q of mean s
        cons = [{"type": "eq", "fun": lambda q: q.sum() - 1}, {"type": "eq", "fun": lambda q: q @ SCORES - s}]
        r = minimize(lambda q: -(counts * np.log(q)).sum(), p, constraints=cons, bounds=[(1e-9, 1)] * 5,
                     method="SLSQP", options={"ftol": 1e-14, "maxiter": 500})
        return -r.fun

    want = best(float(expected_score(100))) - best(float(expected_score(0)))
    assert llr(counts, 0, 100) == pytest.approx(want, rel=1e-6)


def test_llr_sign_and_monotonicity():
    assert llr([0, 0, 0, 0, 0], 0, 100) == 0
    assert llr([0, 1, 2, 5, 10], 0, 100) > 0  # agent 0 scores well: towards H1
    assert llr([10, 5, 2, 1, 0], 0, 100) < 0
    # one more good pair raises the ratio, one more bad pair lowers it
    base = np.array([4, 6, 10, 8, 5])
    assert llr(base + [0, 0, 0, 0, 1], 0, 100) > llr(base, 0, 100) > llr(base + [1, 0, 0, 0, 0], 0, 100)
    # more of the same evidence: the ratio grows in magnitude
    good, bad = np.array([0, 1, 2, 5, 10]), np.array([10, 5, 2, 1, 0])
    assert llr(2 * good, 0, 100) > llr(good, 0, 100) > 0 > llr(bad, 0, 100) > llr(2 * bad, 0, 100)
    # swapping the hypotheses flips the sign
    assert llr(base, 100, 0) == pytest.approx(-llr(base, 0, 100))


def test_llr_batches_independent_tests():
    many = np.array([[0, 1, 2, 5, 10], [10, 5, 2, 1, 0], [0, 0, 0, 0, 0]])
    assert np.allclose(llr(many, 0, 100), [llr(c, 0, 100) for c in many])


def test_llr_refuses_bad_counts():
    with pytest.raises(ValueError, match="five counts"):
        llr([1, 2, 3], 0, 100)
    with pytest.raises(ValueError, match="five counts"):
        llr([1, -1, 0, 0, 0], 0, 100)


def test_status_decides_at_the_bounds():
    t = Sprt(0, 100)
    assert t.status([0, 0, 0, 0, 0]).decision is None
    assert t.status([0, 1, 2, 5, 10]).decision == "H1"
    assert t.status([10, 5, 2, 1, 0]).decision == "H0"
    s = t.status([0, 1, 2, 5, 10])
    assert s.games == 36
    assert str(s) == f"SPRT [0, 100] accepted H1 after 36 games (LLR {s.llr:.2f}, bounds [-2.94, 2.94])"


def test_pairs_are_games_2k_and_2k_plus_1():
    scores = {0: 1.0, 1: 1.0, 2: 0.5, 3: 0.0, 4: 1.0, 7: 0.0, 8: 0.0, 9: 0.5}
    # pairs (0,1) -> 2, (2,3) -> 0.5, (8,9) -> 0.5; 4 and 7 have no partner yet
    assert pair_counts(scores) == (0, 2, 0, 0, 1)


def test_pair_model_has_the_mean_of_its_elo():
    for elo in (-150, 0, 100):
        assert pair_probs(elo).sum() == pytest.approx(1)
        assert pair_probs(elo) @ SCORES == pytest.approx(float(expected_score(elo)))


def test_error_rates_by_a_small_simulation():
    """500 seeded tests at each hypothesis (benchmarks/sprt_error_rates.py runs 10,000)."""
    t = Sprt(0, 100)
    at_h0 = simulate(t, 0, 500, seed=1)
    at_h1 = simulate(t, 100, 500, seed=2)
    assert at_h0["undecided"] == at_h1["undecided"] == 0
    assert at_h0["H1"] < 0.10 and at_h1["H0"] < 0.10  # alpha = beta = 0.05, ~4.5 sd of margin
    assert at_h0["H0"] > 0.9 and at_h1["H1"] > 0.9
    assert at_h0["mean_games"] < 120  # far fewer than a fixed 120-game match on average
