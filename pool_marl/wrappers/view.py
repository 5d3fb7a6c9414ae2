"""How a learner sees the table and acts: the observation mode and the action mode.

One :class:`LearnerView` serves the Gymnasium adapters and a trained player loaded
from a checkpoint, so a network sees exactly what it was trained on. Every mode works
under every ruleset; what the next shot allows (ball in hand and where, a called pocket)
comes from the ruleset's ``constraints(state)``, never from rules of the view's own.

Observation modes: ``"raw"`` (the environment's float64 vector, 52 values or 55 under a
ruleset with ball in hand, :mod:`pool_marl.observation`), ``"canonical"`` (float32 from
the shooter's seat, the same three flags at the end when the ruleset has them,
:mod:`.canonical`) or ``"shots"`` (discrete mode only: the K candidate shots' features,
``K x N_FEATURES`` float32 row by row, :meth:`CandidateShots.features`, for a network
that scores every candidate with the same weights).

Action modes:

- ``"box"``: the ruleset's own action space (a ``Box`` of five numbers; under the
  standard rules its ``Dict`` of the shot, the cue ball's placement and the call).
- ``"unit"``: ``Box(-1, 1, (5,), float32)`` mapped linearly onto the five numbers' box;
  under a ruleset whose action is a ``Dict`` (ball in hand, a called 8) ``(8,)``: the
  five numbers, then the cue ball's placement (x, y mapped onto the rectangle the
  shot's ball in hand allows, ``constraints(state).area``; read only under ball in hand,
  a point touching a ball moved to the nearest legal one by the environment), then the
  call (``[-1, 1]`` cut into equal bins over ``constraints(state).pockets``; read only
  when a call is required).
- ``"discrete"``: ``Discrete(K)`` over :class:`CandidateShots` (each slot places the cue
  ball under ball in hand and calls its own pocket on the 8); the observation becomes
  ``{"observation": ..., "action_mask": int8 (K,)}``, as PettingZoo's classic games give
  it. A masked-out slot is never played: the adapters treat it as a no-op with a
  penalty (see :meth:`LearnerView.masked`).
"""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from pool_marl import observation as raw_codec
from pool_marl.action import HIGH, LOW, Action, parse_action
from pool_marl.rules import Ruleset, get_ruleset
from pool_marl.table_state import TableState
from pool_marl.wrappers import canonical
from pool_marl.wrappers.candidates import N_FEATURES, CandidateShots

OBSERVATIONS = ("raw", "canonical", "shots")
ACTIONS = ("box", "unit", "discrete")
UNIT_PLACED = 8
"""The unit action's size under a ruleset with a ``Dict`` action: 5 numbers, (x, y), the call."""


def _choice(name: str, value: str, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {allowed}, got {value!r}")
    return value


@attrs.frozen
class LearnerView:
    """Observation and action modes (see the module docstring).

    Attributes:
        observation: ``"raw"``, ``"canonical"`` or ``"shots"`` (with ``actions="discrete"``).
        actions: ``"box"``, ``"unit"`` or ``"discrete"``.
        candidates: the discrete action set (``actions="discrete"``).
        rules: the ruleset (its action box, shot limit and legal targets).
    """

    observation: str = attrs.field(default="raw", validator=lambda _, a, v: _choice(a.name, v, OBSERVATIONS))
    actions: str = attrs.field(default="box", validator=lambda _, a, v: _choice(a.name, v, ACTIONS))
    candidates: CandidateShots = attrs.field(factory=CandidateShots)
    rules: Ruleset = attrs.field(default="classroom", converter=get_ruleset)

    def __attrs_post_init__(self) -> None:
        if self.observation == "shots" and self.actions != "discrete":
            raise ValueError(f"observation='shots' describes the candidate shots: it needs actions='discrete', "
                             f"got {self.actions!r}")

    @property
    def _extended(self) -> bool:
        """The ruleset's raw observation carries the standard rules' extra values."""
        return bool(self.rules.extended_observation)

    @property
    def _placed(self) -> bool:
        """The ruleset's action is more than five numbers (a placement, a call)."""
        return not isinstance(self.rules.action_space(), spaces.Box)

    # -- spaces ----------------------------------------------------------------------
    def observation_space(self) -> spaces.Space:
        if self.observation == "shots":
            base = spaces.Box(-1.0, 1.0, (self.candidates.n * N_FEATURES,), dtype=np.float32)
        elif self.observation == "canonical":
            base = canonical.observation_space(self._extended)
        else:
            base = raw_codec.observation_space(self.rules.max_shots, self._extended)
        if self.actions != "discrete":
            return base
        return spaces.Dict({"observation": base,
                            "action_mask": spaces.Box(0, 1, (self.candidates.n,), dtype=np.int8)})

    def action_space(self) -> spaces.Space:
        if self.actions == "unit":
            return spaces.Box(-1.0, 1.0, (UNIT_PLACED if self._placed else 5,), dtype=np.float32)
        if self.actions == "discrete":
            return spaces.Discrete(self.candidates.n)
        return self.rules.action_space()

    # -- seeing ----------------------------------------------------------------------
    def observe(self, state: TableState, seat: int) -> Any:
        """What ``seat`` sees of ``state`` (``state.shooter`` when it acts)."""
        if self.observation == "shots":
            obs = self.candidates.features(state, self.rules).reshape(-1)  # the shooter's shots, as the mask
        elif self.observation == "canonical":
            obs = canonical.encode(state, seat, self.rules.max_shots, self._extended)
        else:
            obs = raw_codec.encode(state, seat, self._extended)
        if self.actions != "discrete":
            return obs
        return {"observation": obs, "action_mask": self.mask(state).astype(np.int8)}

    def observe_raw(self, raw_observation: NDArray) -> Any:
        """The view of an environment observation (what a loaded player sees)."""
        state = raw_codec.decode(raw_observation)
        return self.observe(state, state.shooter)

    def mask(self, state: TableState) -> NDArray[np.bool_]:
        """The legal-slot mask of the discrete mode (all True otherwise)."""
        if self.actions != "discrete":
            raise ValueError("mask: only the discrete action mode has an action mask")
        return self.candidates.shots(state, self.rules)[1]

    # -- acting ----------------------------------------------------------------------
    def masked(self, action: Any, state: TableState) -> bool:
        """True when ``action`` is a discrete slot the mask of ``state`` rules out.

        The adapters never play such a slot: their ``step`` leaves the game as it was
        and returns the same observation, a reward of ``-masked_penalty`` and
        ``info["masked"] = True`` (a learner that follows the mask never meets it; a
        random explorer, e.g. ``action_space.sample()``, loses the step). An index out
        of range is a ``ValueError`` (:meth:`to_action`)."""
        return self.actions == "discrete" and not self.mask(state)[self._index(action)]

    def _index(self, action: Any) -> int:
        a = np.asarray(action)
        if a.size != 1 or not np.issubdtype(a.dtype, np.integer) or not 0 <= int(a) < self.candidates.n:
            raise ValueError(f"action: expected an integer in [0, {self.candidates.n}), got {action!r}")
        return int(a)

    def to_action(self, action: Any, state: TableState) -> Any:
        """The environment action for a learner's action from ``state``: five numbers
        under a ``Box``-action ruleset; under a ``Dict`` one an :class:`Action` with the
        placement under ball in hand and the call when one is required.

        Raises:
            ValueError: a discrete index out of range, or a malformed continuous action.
        """
        if self.actions == "discrete":
            i = self._index(action)
            strike = self.candidates.shots(state, self.rules)[0][i]
            if not self._placed:
                return strike
            allowed = self.rules.constraints(state)
            cues = self.candidates.placements(state, self.rules) if allowed.ball_in_hand is not None else None
            return Action(*strike.tolist(), cue=None if cues is None else (float(cues[i, 0]), float(cues[i, 1])),
                          pocket=self.candidates.pocket(i) if allowed.call_required else None)
        if self.actions == "unit":
            if not self._placed:
                space = self.rules.action_space()
                u = np.clip(parse_action(action), -1.0, 1.0)
                return space.low + (u + 1.0) / 2.0 * (space.high - space.low)
            return self._unit_placed(action, state)
        return action

    def _unit_placed(self, action: Any, state: TableState) -> Action:
        """A unit action of :data:`UNIT_PLACED` values as an :class:`Action`."""
        try:
            u = None if isinstance(action, (str, bytes)) else np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError):
            u = None
        if u is None or u.shape != (UNIT_PLACED,) or not np.isfinite(u).all():
            raise ValueError(f"action: expected {UNIT_PLACED} finite numbers in [-1, 1] (V0, phi, theta, a, b, "
                             f"cue x, cue y, call), got {action!r}")
        u = np.clip(u, -1.0, 1.0)
        strike = LOW + (u[:5] + 1.0) / 2.0 * (HIGH - LOW)
        allowed = self.rules.constraints(state)
        cue = pocket = None
        if allowed.ball_in_hand is not None and allowed.area is not None:
            box = allowed.area
            cue = (box.x0 + (u[5] + 1.0) / 2.0 * (box.x1 - box.x0), box.y0 + (u[6] + 1.0) / 2.0 * (box.y1 - box.y0))
        if allowed.call_required and allowed.pockets:
            n = len(allowed.pockets)
            pocket = allowed.pockets[min(n - 1, int((u[7] + 1.0) / 2.0 * n))]
        return Action(*strike.tolist(), cue=cue, pocket=pocket)
