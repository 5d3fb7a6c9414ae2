"""BasicAgentPro: a UCB bandit over ghost-ball candidates (the course's "MCTS, 50
simulations"). ``docs/agents.md`` maps each step of the spec to the code below."""

from __future__ import annotations

import math

import numpy as np

from agents.core import BasePolicy
from pool_marl.geometry import aim_phi, distance, ghost_ball
from agents.lookahead import as_action, score_shot, score_shots
from agents.placement import choose_break, choose_spot, lookahead_score
from pool_marl.noise import NoiseModel
from pool_marl.observation import decode
from pool_marl.physics import MAX_EVENTS
from pool_marl.rules import Ruleset
from pool_marl.rewards import BASIC_PRO
from pool_marl.table_state import BALL_INDEX, CUE, POCKETS, TableState

PRO_NOISE = NoiseModel(sigma=(0.1, 0.15, 0.1, 0.005, 0.005))
"""BasicAgentPro's own look-ahead noise (V0, phi, theta, a, b), not the environment's."""


def ghost_candidates(state: TableState, targets: tuple[str, ...]) -> list[np.ndarray]:
    """Four actions per (target, pocket) ghost-ball aim: base speed v = clip(1.5 + 1.5 d,
    1, 6) with d the cue-to-ghost distance; (v, phi), (min(v + 1.5, 7.5), phi),
    (v, phi + 0.5), (v, phi - 0.5); theta = a = b = 0."""
    cue = state.xy[BALL_INDEX[CUE]]
    out = []
    for t in targets:
        tp = state.xy[BALL_INDEX[t]]
        for pxy in POCKETS.values():
            ghost = ghost_ball(tp, np.asarray(pxy))
            phi = aim_phi(cue, ghost)
            v = float(np.clip(1.5 + 1.5 * distance(cue, ghost), 1.0, 6.0))
            for V0, p in ((v, phi), (min(v + 1.5, 7.5), phi), (v, phi + 0.5), (v, phi - 0.5)):
                out.append(np.array([V0, p % 360.0, 0.0, 0.0, 0.0]))
    return out


def ghost_pockets(targets: tuple[str, ...]) -> list[str]:
    """The pocket each of :func:`ghost_candidates`' actions aims at (the call on the 8)."""
    return [pid for _ in targets for pid in POCKETS for _ in range(4)]


def normalise(score: float) -> float:
    """(score + 500) / 650, clipped to [0, 1]."""
    return min(1.0, max(0.0, (score + 500.0) / 650.0))


class BasicAgentPro(BasePolicy):
    """UCB1 over shuffled ghost-ball candidates with noisy simulations.

    Args:
        seed: seed of the agent's own generator (shuffle, look-ahead noise).
        n_candidates: candidates kept after the shuffle (30).
        n_sims: noisy simulations a decision (50).
        c: the UCB exploration constant (1.414).
        noise: the look-ahead noise (:data:`PRO_NOISE`).
        max_events: pooltool event cap of a look-ahead shot.
        rules: the game's ruleset (name or object): targets, placement, the judge.
        threads: threads of the look-ahead's batch calls (None: the process's cores;
            the same decisions on any count).
    """

    name = "basic_pro"

    def __init__(
        self,
        seed: int | None = None,
        *,
        n_candidates: int = 30,
        n_sims: int = 50,
        c: float = 1.414,
        noise: NoiseModel = PRO_NOISE,
        max_events: int = MAX_EVENTS,
        rules: str | Ruleset = "classroom",
        threads: int | None = None,
    ):
        self.n_candidates, self.n_sims, self.c = n_candidates, n_sims, c
        self.threads = threads
        self.noise, self.max_events = noise, max_events
        super().__init__(seed, rules=rules)

    def act(self, observation: np.ndarray) -> np.ndarray:
        state = decode(observation)
        if self.rules.constraints(state).is_break:  # a placement where the rules allow and a power break
            return self.finish(*choose_break(state, self.rules, BASIC_PRO, max_events=self.max_events,
                                             threads=self.threads))
        # Ball in hand (if the rules give it): the spot its own look-ahead likes best.
        state = choose_spot(state, self.rules, lambda s: lookahead_score(s, self.rules, BASIC_PRO,
                                                                         max_events=self.max_events,
                                                                         threads=self.threads))
        targets = self.rules.legal_targets(state)
        cands, pockets = ghost_candidates(state, targets), ghost_pockets(targets)
        order = self.rng.permutation(len(cands))[: self.n_candidates]
        cands = [as_action(state, cands[i], pockets[i]) for i in order]
        n = len(cands)
        visits = np.zeros(n)
        total = np.zeros(n)
        # The first pass plays every candidate once: independent shots, one batch call
        # (noise drawn in the loop's order); UCB then picks one shot at a time.
        first = score_shots(state, cands[: self.n_sims], BASIC_PRO, rules=self.rules, rng=self.rng,
                            noise=self.noise, max_events=self.max_events, threads=self.threads)
        for i, s in enumerate(first):
            visits[i] += 1
            total[i] += normalise(s)
        for _ in range(len(first), self.n_sims):
            mean = total / visits
            i = int(np.argmax(mean + self.c * np.sqrt(math.log(visits.sum() + 1) / visits)))
            s = score_shot(state, cands[i], BASIC_PRO, rules=self.rules, rng=self.rng, noise=self.noise,
                           max_events=self.max_events)
            visits[i] += 1
            total[i] += normalise(s)
        seen = visits > 0
        mean = np.where(seen, total / np.maximum(visits, 1), -np.inf)
        best = cands[int(np.argmax(mean))]
        return self.finish(state, best.to_array(), best.pocket)
