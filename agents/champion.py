"""ChampionAgent: expected outcome under the known noise, position and safety play, an
adaptive simulation budget and a break searched offline.

A decision, in order (each ingredient a switch, for the ablation):

1. **Break** (``book``): on the untouched rack, play the break shipped in
   ``agents/data/champion_break.json`` for the game's ruleset (found by
   ``benchmarks/champion_break.py``): under the classroom rules one for the breaker's
   group (the head ball is always a solid slot, so the stripes' break reaches a stripe
   past it); under the standard rules one for the open table's break, with its cue ball
   placement in the kitchen. Without a shipped break the rack is played like any table.
   **Ball in hand** (standard rules): the spot is searched by the shared
   :func:`agents.placement.choose_spot` (the ruleset's legal grid, geometric pre-score),
   its best few scored by the champion's own noise-free look-ahead (:meth:`_spot_value`);
   the shot is then planned from the placed table.
2. **Candidates**: for the best shot ideas (:func:`agents.position.shot_ideas`:
   straight pots; with ``rich`` also banks and kicks) speed variants and (``rich``)
   draw / follow / side variants; with ``safety``, soft full / half-ball contacts on
   each legal target, which pot nothing and pass the turn.
3. **Screening**: one noise-free simulation each, valued like the noisy ones below; the
   best ``n_keep`` go on, plus fine aim variants of the best few.
4. **Noisy evaluation** (``adaptive``: successive halving, else an even split): each
   simulation under the environment's Table I noise is judged by the one judge
   (:func:`pool_marl.simulate_and_judge`) and valued as the shooter's chance to win:
   1 for a won game, 0 for a lost one, the leave's value when the shooter keeps the
   table, one minus the opponent's when the turn passes
   (:class:`agents.position.LeaveValue`; ``position`` off values a leave by the ball
   counts only). A candidate's score is its mean minus ``risk`` times the spread;
   with ``veto`` any candidate that lost the game in any sample is ruled out. Every
   candidate carries a called pocket (its pot's pocket; a safety's nearest one), which
   the judge reads when the shot is at the 8 (:meth:`BasePolicy.finish`).

The budget is counted in simulation cost units (one per simulation plus one per
``EVENTS_PER_UNIT`` pooltool events), never in wall time, so a decision depends on the
seed alone. Independent simulations (a screening stretch, the fine variants, one pass
of the noisy evaluation over the live candidates, the ball-in-hand spot's ideas) go
through one batch call (:func:`pool_marl.batch.simulate_batch`), the noise drawn in the
order of the one-at-a-time loop, so the decision is the same on any thread count.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import attrs
import numpy as np

from agents.core import BasePolicy
from pool_marl.geometry import aim_phi, distance
from agents.lookahead import as_action, nearest_pocket
from agents.placement import choose_spot
from agents.position import LeaveValue, ShotIdea, shot_ideas
from pool_marl.noise import NoiseModel
from pool_marl.observation import decode
from pool_marl.physics import MAX_EVENTS
from pool_marl import batch
from pool_marl.rules import EndReason, Ruleset, ShotOutcome
from pool_marl.table_state import BALL_INDEX, CUE, EIGHT, R, TableState

BREAK_FILE = Path(__file__).with_name("data") / "champion_break.json"
EVENTS_PER_UNIT = 25
"""pooltool events that cost about as much as one simulation's fixed overhead."""
LOSSES = (EndReason.EIGHT_EARLY, EndReason.CUE_AND_EIGHT, EndReason.EIGHT_WRONG_POCKET, EndReason.EIGHT_FOUL,
          EndReason.EIGHT_OFF_TABLE)
"""The ways the 8 loses a game (the classroom rules know the first two)."""
RACK_START = np.array([0.6, 0.23])
"""The cue ball's start in pooltool's rack, as fractions of the table (w, l)."""

SPEEDS_PLAIN = ((1.0, 0.0, 0.0), (0.75, 0.0, 0.0), (1.35, 0.0, 0.0), (1.7, 0.0, 0.0))
SPEEDS_RICH = SPEEDS_PLAIN[:3] + (
    (1.0, 0.0, 0.3), (1.0, 0.0, -0.35), (1.3, 0.0, -0.35), (1.0, 0.25, 0.0), (1.0, -0.25, 0.0),
)
"""Variants of a shot idea: (speed factor, side a, vertical b: + follow, - draw)."""
SAFETY_SPEEDS = (1.2, 2.2)
SAFETY_CUTS = (0.0, 0.5, -0.5)
"""Safety contacts: the cue ball's offset at contact, as a fraction of 2R (0 full ball,
0.5 half ball either side)."""


def base_speed(travel: float) -> float:
    """Cue speed for a pot: min(4.5, max(1.8, 1.5 + 0.7 travel)) (NewAgent's rule)."""
    return min(4.5, max(1.8, 1.5 + 0.7 * travel))


@attrs.frozen
class Break:
    """A shipped break: the five numbers and (under ball in hand) the cue ball's spot."""

    action: np.ndarray
    cue: tuple[float, float] | None = None


BOOK_KEYS = ("solid", "stripe", "standard")
"""The shipped breaks: the classroom breaker's group, or the standard rules' break."""


def load_break(path: Path = BREAK_FILE) -> dict[str, Break]:
    """The shipped breaks by :data:`BOOK_KEYS`; empty if the file is missing."""
    if not path.exists():
        return {}
    data = json.loads(path.read_text())
    return {
        k: Break(np.array([data[k]["action"][f] for f in ("V0", "phi", "theta", "a", "b")], dtype=np.float64),
                 tuple(data[k]["cue"]) if data[k].get("cue") else None)
        for k in BOOK_KEYS if k in data
    }


def is_rack(state: TableState) -> bool:
    """The untouched rack: every ball on the table, the cue ball on its start spot and
    the object balls packed in the triangle."""
    from pool_marl.table_state import TABLE

    if state.pocketed.any():
        return False
    start = RACK_START * (TABLE.w, TABLE.l)
    if distance(state.xy[BALL_INDEX[CUE]], start) > 0.01:
        return False
    obj = state.xy[1:]
    return float(np.max(np.linalg.norm(obj - obj.mean(axis=0), axis=1))) < 6 * R


@attrs.define
class Arm:
    """A candidate under evaluation: its action and its sampled values."""

    action: np.ndarray
    label: str
    prior: float = 0.0
    pocket: str | None = None
    values: list[float] = attrs.Factory(list)
    lost: int = 0

    def score(self, risk: float) -> float:
        if not self.values:
            return -math.inf
        v = np.asarray(self.values)
        return float(v.mean() - risk * v.std())


class ChampionAgent(BasePolicy):
    """Our strongest player (see the module docstring for the pipeline); it plays the
    ruleset it is given (classroom or standard) by asking it.

    Args:
        seed: seed of the agent's own generator (the noise of its look-ahead).
        rules: the game's ruleset (name or object): its ``legal_targets`` and the judge.
        budget: simulation cost units a decision (a mid-game decision: 191 units in 1.8 s).
        screen_share: at most this share of the budget goes to noise-free screening.
        n_ideas: shot ideas expanded into candidates.
        n_keep: candidates going from screening to the noisy evaluation.
        n_fine: best screened candidates that get fine aim variants (+-``fine_phi``).
        risk: score = mean - risk * std of the sampled values.
        q: the leave value's generic per-shot pot chance.
        veto, adaptive, rich, position, safety, book: the ingredients (all on).
        leave: what a table at rest is worth to its shooter (a callable of the
            state); None: the hand-written :class:`agents.position.LeaveValue`
            (``position`` and ``q`` set it up). A learned player passes its own
            (:class:`agents.value_player.LearnedValue`).
        noise: the noise of the look-ahead (the environment's Table I).
        max_events: pooltool event cap of a look-ahead shot.
        threads: threads of the look-ahead's batch calls (None: the process's cores;
            the same decisions on any count).
    """

    name = "champion"

    def __init__(
        self,
        seed: int | None = None,
        *,
        rules: str | Ruleset = "classroom",
        budget: float = 780.0,
        screen_share: float = 0.4,
        n_ideas: int = 8,
        n_keep: int = 12,
        n_fine: int = 3,
        fine_phi: float = 0.3,
        risk: float = 0.25,
        q: float = 0.55,
        veto: bool = True,
        adaptive: bool = True,
        rich: bool = True,
        position: bool = True,
        safety: bool = True,
        book: bool = True,
        noise: NoiseModel | None = None,
        max_events: int = MAX_EVENTS,
        threads: int | None = None,
        leave: Callable[[TableState], float] | None = None,
    ):
        super().__init__(seed, rules=rules)
        self.threads = threads
        self.budget, self.screen_share = budget, screen_share
        self.n_ideas, self.n_keep, self.n_fine, self.fine_phi = n_ideas, n_keep, n_fine, fine_phi
        self.risk, self.veto, self.adaptive = risk, veto, adaptive
        self.rich, self.safety = rich, safety
        self.leave = LeaveValue(self.rules, q=q, geometric=position) if leave is None else leave
        self.breaks = load_break() if book else {}
        self.noise = NoiseModel() if noise is None else noise
        self.max_events = max_events
        self.spent = 0.0
        self.last_value: float | None = None
        """The chosen shot's mean sampled value, the search's estimate of the shooter's
        chance to win (None for a shipped break or a fallback shot)."""

    # -- simulations -------------------------------------------------------------------
    def _outcomes(self, state: TableState, arms: list[Arm], noisy: bool) -> list[ShotOutcome]:
        """The arms' shots from ``state`` in one batch call (noise drawn in arm order);
        their cost is not counted yet (:meth:`_record` counts it)."""
        actions = [as_action(state, a.action, a.pocket) if self.dict_action else a.action for a in arms]
        return batch.simulate_batch(state, actions, rules=self.rules, rng=self.rng if noisy else None,
                                    noise=self.noise if noisy else None, max_events=self.max_events,
                                    threads=self.threads)

    def value(self, me: int, o: ShotOutcome) -> float:
        """The shooter's chance to win after outcome ``o``."""
        if o.done:
            return 0.5 if o.winner is None else float(o.winner == me)
        v = self.leave(o.next_state)
        return v if o.next_state.shooter == me else 1.0 - v

    def _record(self, state: TableState, arm: Arm, o: ShotOutcome) -> None:
        """One simulation of ``arm``: its cost spent, its value and loss recorded."""
        self.spent += 1.0 + o.shot.n_events / EVENTS_PER_UNIT
        arm.values.append(self.value(state.shooter, o))
        arm.lost += o.end in LOSSES and o.winner != state.shooter

    def _sample(self, state: TableState, arms: list[Arm], noisy: bool = True) -> None:
        """One simulation of each of ``arms``, recorded in order."""
        for arm, o in zip(arms, self._outcomes(state, arms, noisy)):
            self._record(state, arm, o)

    # -- the decision ------------------------------------------------------------------
    def act(self, observation: np.ndarray) -> np.ndarray:
        state = decode(observation)
        self.spent = 0.0
        self.last_value = None
        book = self._book(state)
        if book is not None:
            if self.rules.constraints(state).ball_in_hand is not None:
                state = self.rules.place_cue(state, book.cue or state.position(CUE), clip=True)
            return self.finish(state, book.action)
        state = choose_spot(state, self.rules, self._spot_value)  # ball in hand: the spot
        targets = self.rules.legal_targets(state)
        arms = self._candidates(state, targets)
        if not arms:
            return self._fallback(state, targets)
        arms = self._screen(state, arms)
        best = self._evaluate(state, arms)
        self.last_value = float(np.mean(best.values)) if best.values else None
        return self.finish(state, best.action, best.pocket)

    def _book(self, state: TableState) -> Break | None:
        """The shipped break for this table, if it is the rack: the ruleset's opening
        break (standard), or the classroom rack of the breaker's group."""
        if self.rules.constraints(state).is_break:
            return self.breaks.get(self.rules.name)
        group = state.groups[state.shooter]
        return self.breaks.get(str(group)) if group is not None and is_rack(state) else None

    def _spot_value(self, placed: TableState) -> float:
        """A ball-in-hand spot, by the champion's noise-free look-ahead: the best value
        of the base-speed shot at each of its 3 best shot ideas."""
        ideas = [i for i in shot_ideas(placed, self.rules.legal_targets(placed), banks=False) if i.p > 0][:3]
        arms = [Arm(np.array([base_speed(i.travel), i.phi, 0, 0, 0]), "spot", pocket=i.pocket) for i in ideas]
        self._sample(placed, arms, noisy=False)
        return max((arm.values[0] for arm in arms), default=-math.inf)

    def _candidates(self, state: TableState, targets: tuple[str, ...]) -> list[Arm]:
        ideas = [i for i in shot_ideas(state, targets, banks=self.rich) if i.p > 0][: self.n_ideas]
        arms = []
        for idea in ideas:
            v = base_speed(idea.travel)
            for f, a, b in SPEEDS_RICH if self.rich else SPEEDS_PLAIN:
                arms.append(Arm(np.array([min(v * f, 7.0), idea.phi, 0.0, a, b]),
                                f"{idea.kind}:{idea.target}>{idea.pocket}", idea.p, idea.pocket))
        if self.safety or not arms:
            arms += self._safeties(state, targets)
        return arms

    def _safeties(self, state: TableState, targets: tuple[str, ...]) -> list[Arm]:
        """Soft contacts on the nearest legal targets (full ball, half ball each side)."""
        cue = state.xy[BALL_INDEX[CUE]]
        near = sorted(targets, key=lambda t: distance(cue, state.xy[BALL_INDEX[t]]))[:4]
        arms = []
        for t in near:
            tp = state.xy[BALL_INDEX[t]]
            d = max(distance(cue, tp), 2 * R + 1e-6)
            centre = aim_phi(cue, tp)
            for k in SAFETY_CUTS:
                phi = centre + math.degrees(math.asin(min(1.0, 2 * R * k / d)))
                for v in SAFETY_SPEEDS:
                    arms.append(Arm(np.array([v, phi % 360.0, 0.0, 0.0, 0.0]), f"safety:{t}", 0.0,
                                    nearest_pocket(state, t)))
        return arms

    def _screen(self, state: TableState, arms: list[Arm]) -> list[Arm]:
        """One noise-free simulation per candidate (best ideas first, within the
        screening share); the best ``n_keep`` plus fine aim variants of the top few."""
        cap = self.screen_share * self.budget
        done: list[Arm] = []
        cost, stop = 0.0, False  # the screening's cost so far (it sizes the stretches)
        while not stop and len(done) < len(arms):
            if self.spent >= cap and len(done) >= self.n_keep:
                break
            # A stretch in one batch: the arms surely screened (up to n_keep), else as many
            # as the share left buys at the mean cost so far; any past the cap are dropped.
            more = self.n_keep - len(done)
            if more <= 0:
                more = max(1, math.ceil((cap - self.spent) / (cost / len(done)))) if done else 1
            stretch = arms[len(done): len(done) + more]
            for arm, o in zip(stretch, self._outcomes(state, stretch, noisy=False)):
                if self.spent >= cap and len(done) >= self.n_keep:
                    stop = True
                    break
                before = self.spent
                self._record(state, arm, o)
                cost += self.spent - before
                done.append(arm)
        done.sort(key=lambda a: -(a.values[0] - (1.0 if a.lost else 0.0)))
        keep = done[: self.n_keep]
        fines = []
        for arm in keep[: self.n_fine]:
            for d in (-self.fine_phi, self.fine_phi):
                act = arm.action.copy()
                act[1] = (act[1] + d) % 360.0
                fines.append(Arm(act, arm.label + f"{d:+.1f}", arm.prior, arm.pocket))
        self._sample(state, fines, noisy=False)
        keep += fines
        keep.sort(key=lambda a: -(a.values[0] - (1.0 if a.lost else 0.0)))
        for arm in keep:  # the noise-free value ranked them; the noisy ones decide
            arm.values.clear()
            arm.lost = 0
        return keep[: self.n_keep]

    def _key(self, arm: Arm) -> float:
        if self.veto and arm.lost:
            return -1.0 - arm.lost / max(len(arm.values), 1)
        return arm.score(self.risk)

    def _evaluate(self, state: TableState, arms: list[Arm]) -> Arm:
        """Noisy simulations over ``arms`` until the budget is spent: successive
        halving (``adaptive``) or an even split; the best by :meth:`_key`."""
        alive = list(arms)
        rounds = max(1, math.ceil(math.log2(len(alive)))) if self.adaptive else 1
        unit = max(self.spent / max(len(arms) + 2 * self.n_fine, 1), 1.0)  # screening cost a sim
        for r in range(rounds):
            left = self.budget - self.spent
            if left <= 0 and r > 0:
                break
            per = max(2, int(left / (rounds - r) / (len(alive) * unit)))
            for _ in range(per):  # a pass: each live arm once (only its own sample can veto it)
                self._sample(state, [arm for arm in alive if not (self.veto and arm.lost)])
            alive.sort(key=self._key, reverse=True)
            if self.adaptive and r < rounds - 1:
                alive = alive[: max(2, math.ceil(len(alive) / 2))]
        return alive[0]

    def _fallback(self, state: TableState, targets: tuple[str, ...]) -> np.ndarray:
        """Straight at the nearest legal target, V0 = 2."""
        cue = state.xy[BALL_INDEX[CUE]]
        nearest = min(targets, key=lambda t: distance(cue, state.xy[BALL_INDEX[t]]))
        strike = np.array([2.0, aim_phi(cue, state.xy[BALL_INDEX[nearest]]), 0.0, 0.0, 0.0])
        return self.finish(state, strike, nearest_pocket(state, nearest))
