"""NewAgent: the seed paper's hybrid player (geometry, fast screening, noise robustness,
local optimisation, fallback).

The pipeline, with the seed's parameters (24 candidates, 6 noise-tested, 3 noisy trials,
10 local rounds); ``docs/agents.md`` maps each step of the spec to the code below.
"""

from __future__ import annotations

import attrs
import numpy as np

from agents.core import BasePolicy
from pool_marl.geometry import aim_phi, distance
from agents.pairs import S_PATH, PairPlan, analyse_pairs, base_speed  # noqa: F401 (S_PATH: re-exported)
from agents.lookahead import as_action, nearest_pocket, score_shots
from agents.placement import choose_break, choose_spot, lookahead_score
from pool_marl.noise import NoiseModel
from pool_marl.observation import decode
from pool_marl.physics import MAX_EVENTS
from pool_marl.rules import Ruleset
from pool_marl.rewards import NEW_AGENT
from pool_marl.table_state import BALL_INDEX, CUE, EIGHT, R, TableState

SPEED_VARIANTS: tuple[float, ...] = (-0.3, 0.0, 0.3, 0.6)
LOCAL_MOVES: tuple[tuple[float, float], ...] = ((2.0, 0.0), (0.0, 0.4), (1.0, 0.2), (0.5, 0.0))
"""Local-optimisation rounds cycle through these (phi half-range deg, V0 half-range m/s):
phi U(-2, 2); V0 U(-0.4, 0.4); both with smaller ranges (half: phi 1, V0 0.2, our
choice, the seed gives no numbers); fine phi U(-0.5, 0.5)."""

@attrs.frozen
class Candidate:
    """One candidate shot.

    Attributes:
        action: the five action numbers.
        pair: the (target, pocket) analysis it was built from (None for none).
        s_ideal: its noise-free score, 8-risk penalty included (step 3).
    """

    action: np.ndarray = attrs.field(eq=False)
    pair: PairPlan | None
    s_ideal: float = 0.0

class NewAgent(BasePolicy):
    """The seed's four-stage hybrid planner (plus local optimisation and a fallback).

    Args:
        seed: seed of the agent's own generator (noise trials, local perturbations).
        n_candidates: candidates built from the best pairs (24).
        n_robust: candidates noise-tested (6).
        n_noisy: noisy simulations per tested candidate (3).
        n_local: local-optimisation rounds (10) on the best noise-tested candidate.
        early_stop: step 4's noise tests stop at the first S_combined >= this (40).
        refine_always: run the local optimisation after an early stop too (default,
            the reading that reproduces the seed's strength); False runs it only when
            no noise-tested candidate reached ``early_stop`` (faster, weaker; see
            ``benchmarks/results/strength.md``).
        fallback_below: fall back when the best score is <= this (-200).
        noise: the noise model of the robustness trials (the environment's Table I).
        max_events: pooltool event cap of a look-ahead shot.
        rules: the game's ruleset (name or object): targets, placement, the judge.
        threads: threads of the look-ahead's batch calls (None: the process's cores;
            the same decisions on any count).
    """

    name = "new"

    def __init__(
        self,
        seed: int | None = None,
        *,
        n_candidates: int = 24,
        n_robust: int = 6,
        n_noisy: int = 3,
        n_local: int = 10,
        early_stop: float = 40.0,
        refine_always: bool = True,
        fallback_below: float = -200.0,
        noise: NoiseModel | None = None,
        max_events: int = MAX_EVENTS,
        rules: str | Ruleset = "classroom",
        threads: int | None = None,
    ):
        self.threads = threads
        self.n_candidates, self.n_robust, self.n_noisy, self.n_local = n_candidates, n_robust, n_noisy, n_local
        self.early_stop, self.fallback_below = early_stop, fallback_below
        self.refine_always = refine_always
        self.noise = NoiseModel() if noise is None else noise
        self.max_events = max_events
        super().__init__(seed, rules=rules)

    def _scores(self, state: TableState, cands: list[Candidate], noisy: list[bool]) -> list[float]:
        """The look-ahead scores of ``cands[k]`` (noise on where ``noisy[k]``; the call:
        its pair's pocket), in one batch call: the noisy ones draw from the agent's
        generator in list order, as one call each would."""
        actions = [as_action(state, c.action, c.pair.pocket if c.pair else None) for c in cands]
        return score_shots(state, actions, NEW_AGENT, rules=self.rules,
                           rng=[self.rng if z else None for z in noisy], noise=[self.noise if z else None for z in noisy],
                           max_events=self.max_events, threads=self.threads)

    def act(self, observation: np.ndarray) -> np.ndarray:
        state = decode(observation)
        if self.rules.constraints(state).is_break:  # a placement where the rules allow and a power break
            return self.finish(*choose_break(state, self.rules, NEW_AGENT, max_events=self.max_events,
                                             threads=self.threads))
        # Ball in hand (if the rules give it): the spot its own look-ahead likes best.
        state = choose_spot(state, self.rules, self._spot_score)
        targets = self.rules.legal_targets(state)
        plans = analyse_pairs(state, targets)

        # Step 2: aim at the ghost ball, four speeds a pair, best pairs first.
        cands: list[Candidate] = []
        for plan in plans:
            v = base_speed(plan)
            for dv in SPEED_VARIANTS:
                if len(cands) < self.n_candidates:
                    cands.append(Candidate(np.array([v + dv, plan.phi, 0.0, 0.0, 0.0]), plan))

        # Step 3: noise-free screening; 8-risk candidates scoring below 50 lose 100.
        screened = self._screen(state, cands)
        screened.sort(key=lambda c: -c.s_ideal)

        # Step 4: noise robustness, S_combined = 0.4 S_ideal + 0.6 mean(S_noisy).
        best, best_comb = None, -np.inf
        for c in screened[: self.n_robust]:
            comb = self._robust(state, c)
            if comb > best_comb:
                best, best_comb = c, comb
            if comb >= self.early_stop:
                break

        # Step 5: local optimisation of the best (the early stop ends step 4 only,
        # unless refine_always is off).
        if best is not None and (self.refine_always or best_comb < self.early_stop):
            best, best_comb = self._local(state, best, best_comb)

        # Step 6: fallback.
        if best is None or best_comb <= self.fallback_below:
            return self._fallback(state, targets)
        return self.finish(state, best.action, best.pair.pocket if best.pair else None)

    def _spot_score(self, placed: TableState) -> float:
        """A ball-in-hand spot, by the noise-free look-ahead of its two best pairs."""
        return lookahead_score(placed, self.rules, NEW_AGENT, max_events=self.max_events, threads=self.threads)

    def _screen(self, state: TableState, cands: list[Candidate], scores: list[float] | None = None) -> list[Candidate]:
        """Step 3: each candidate with its noise-free score S_ideal (``scores``, else
        simulated in one batch); a candidate flagged for 8-ball risk scoring below 50
        loses 100 more."""
        if scores is None:
            scores = self._scores(state, cands, [False] * len(cands))
        out = []
        for c, s in zip(cands, scores):
            if c.pair is not None and c.pair.eight_risk and s < 50:
                s -= 100.0
            out.append(Candidate(c.action, c.pair, s))
        return out

    def _local(self, state: TableState, best: Candidate, best_comb: float) -> tuple[Candidate, float]:
        """Step 5: random perturbations of the best action, each scored as in step 4
        (S_combined: one noise-free and ``n_noisy`` noisy simulations, one batch call a
        round); an improvement replaces the best."""
        for i in range(self.n_local):
            dphi, dv = LOCAL_MOVES[i % len(LOCAL_MOVES)]
            a = best.action.copy()
            a[1] = (a[1] + self.rng.uniform(-dphi, dphi)) % 360.0 if dphi else a[1]
            a[0] = float(np.clip(a[0] + self.rng.uniform(-dv, dv), 0.5, 8.0)) if dv else a[0]
            trial = Candidate(a, best.pair)
            scores = self._scores(state, [trial] * (1 + self.n_noisy), [False] + [True] * self.n_noisy)
            c = self._screen(state, [trial], scores[:1])[0]
            comb = self._combined(c, scores[1:])
            if comb > best_comb:
                best, best_comb = c, comb
        return best, best_comb

    def _robust(self, state: TableState, c: Candidate) -> float:
        """S_combined of ``c`` over ``n_noisy`` noisy trials (one batch call)."""
        return self._combined(c, self._scores(state, [c] * self.n_noisy, [True] * self.n_noisy))

    @staticmethod
    def _combined(c: Candidate, noisy: list[float]) -> float:
        """S_combined = 0.4 S_ideal + 0.6 mean(S_noisy)."""
        return 0.4 * c.s_ideal + 0.6 * float(np.mean(noisy))

    def _fallback(self, state: TableState, targets: tuple[str, ...]) -> np.ndarray:
        """Aim straight at the nearest legal target with V0 = 2.0."""
        cue = state.xy[BALL_INDEX[CUE]]
        nearest = min(targets, key=lambda t: distance(cue, state.xy[BALL_INDEX[t]]))
        strike = np.array([2.0, aim_phi(cue, state.xy[BALL_INDEX[nearest]]), 0.0, 0.0, 0.0])
        return self.finish(state, strike, nearest_pocket(state, nearest))
