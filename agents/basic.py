"""BasicAgent: Bayesian optimisation over the whole action box (the course baseline).

``docs/agents.md`` maps each step of the spec to the code below.
"""

from __future__ import annotations

import numpy as np
from bayes_opt import BayesianOptimization, SequentialDomainReductionTransformer
from sklearn.gaussian_process.kernels import Matern
from threadpoolctl import threadpool_limits

from agents.core import BasePolicy
from agents.lookahead import score_and_call, score_shot
from agents.placement import choose_break, choose_spot, lookahead_score
from pool_marl.action import FIELDS, HIGH, LOW
from pool_marl.observation import decode
from pool_marl.physics import MAX_EVENTS
from pool_marl.rules import Ruleset
from pool_marl.rewards import BASIC

PBOUNDS: dict[str, tuple[float, float]] = {f: (float(lo), float(hi)) for f, lo, hi in zip(FIELDS, LOW, HIGH)}
"""The search space: V0 0.5-8, phi 0-360, theta 0-90, a and b +-0.5."""


class BasicAgent(BasePolicy):
    """Gaussian-process Bayesian optimisation of one noise-free simulated shot.

    Args:
        seed: seed of the agent's own generator (a fresh optimiser seed per decision,
            the random fallback).
        init_points: random points probed first (20).
        n_iter: guided iterations after them (10).
        threshold: below this best score the agent plays a uniform random action (10).
        max_events: pooltool event cap of a look-ahead shot.
        rules: the game's ruleset (name or object): targets, placement, the judge.
        blas_threads: BLAS threads while deciding (1; None leaves the process setting).
            The GP's 5-D, 30-point linear algebra gains nothing from threads, and on a
            loaded machine OpenBLAS's threads waiting for each other made a decision
            3-6x slower (see ``benchmarks/results/agent_speed.md``). Also makes the
            floating-point result independent of the core count.
    """

    name = "basic"

    def __init__(
        self,
        seed: int | None = None,
        *,
        init_points: int = 20,
        n_iter: int = 10,
        threshold: float = 10.0,
        max_events: int = MAX_EVENTS,
        rules: str | Ruleset = "classroom",
        blas_threads: int | None = 1,
    ):
        self.init_points, self.n_iter, self.threshold = init_points, n_iter, threshold
        self.max_events, self.blas_threads = max_events, blas_threads
        super().__init__(seed, rules=rules)

    def optimiser(self, objective, seed: int) -> BayesianOptimization:
        """The course's optimiser: GP with a Matern(nu=2.5) kernel, alpha 1e-2,
        10 restarts (sklearn defaults otherwise, as the course code built it), and
        sequential domain reduction (gamma_osc 0.8, gamma_pan 1.0)."""
        opt = BayesianOptimization(
            f=objective,
            pbounds=PBOUNDS,
            random_state=seed,
            verbose=0,
            bounds_transformer=SequentialDomainReductionTransformer(gamma_osc=0.8, gamma_pan=1.0),
        )
        opt.set_gp_params(
            kernel=Matern(nu=2.5), alpha=1e-2, n_restarts_optimizer=10, normalize_y=False,
            random_state=seed,
        )
        return opt

    def act(self, observation: np.ndarray) -> np.ndarray:
        state = decode(observation)
        if self.rules.constraints(state).is_break:  # a placement where the rules allow and a power break
            return self.finish(*choose_break(state, self.rules, BASIC, max_events=self.max_events))
        # Ball in hand (if the rules give it): the spot its own look-ahead likes best.
        state = choose_spot(state, self.rules, lambda s: lookahead_score(s, self.rules, BASIC,
                                                                         max_events=self.max_events))
        calls: dict[tuple[float, ...], str] = {}

        def objective(V0, phi, theta, a, b):
            strike = np.array([V0, phi, theta, a, b])
            if not self.dict_action:
                return score_shot(state, strike, BASIC, rules=self.rules, max_events=self.max_events)
            # Called where the noise-free 8 drops (the judge reads the call on the 8 only).
            score, calls[tuple(strike)] = score_and_call(state, strike, BASIC, rules=self.rules,
                                                         max_events=self.max_events)
            return score

        opt = self.optimiser(objective, int(self.rng.integers(1_000_000)))
        with threadpool_limits(limits=self.blas_threads, user_api="blas"):
            opt.maximize(init_points=self.init_points, n_iter=self.n_iter)
        best = opt.max
        if best is None or best["target"] < self.threshold:
            strike = self.rng.uniform(LOW, HIGH)
        else:
            strike = np.array([float(best["params"][f]) for f in FIELDS])
        call = calls.get(tuple(strike))
        if self.dict_action and call is None:
            call = score_and_call(state, strike, BASIC, rules=self.rules, max_events=self.max_events)[1]
        return self.finish(state, strike, call)
