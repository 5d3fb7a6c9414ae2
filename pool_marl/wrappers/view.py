"""How a learner sees the table and acts: the observation mode and the action mode.

One :class:`LearnerView` serves the Gymnasium adapters and a trained player loaded
from a checkpoint, so a network sees exactly what it was trained on.

Observation modes: ``"raw"`` (the environment's 52 float64, :mod:`pool_marl.observation`),
``"canonical"`` (52 float32 from the shooter's seat, :mod:`.canonical`) or ``"shots"``
(discrete mode only: the K candidate shots' features, ``K x N_FEATURES`` float32 row by
row, :meth:`CandidateShots.features`, for a network that scores every candidate with the
same weights). Action modes:
``"box"`` (the ruleset's action box), ``"unit"`` (``Box(-1, 1, (5,), float32)`` mapped
linearly onto the box) or ``"discrete"`` (``Discrete(K)`` over :class:`CandidateShots`;
the observation becomes ``{"observation": ..., "action_mask": int8 (K,)}``, as
PettingZoo's classic games give it).
"""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from pool_marl import observation as raw_codec
from pool_marl.action import parse_action
from pool_marl.rules import Ruleset, get_ruleset
from pool_marl.table_state import TableState
from pool_marl.wrappers import canonical
from pool_marl.wrappers.candidates import N_FEATURES, CandidateShots

OBSERVATIONS = ("raw", "canonical", "shots")
ACTIONS = ("box", "unit", "discrete")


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
        if self.actions != "box" and not isinstance(self.rules.action_space(), spaces.Box):
            raise ValueError(f"actions={self.actions!r} needs a Box action space; ruleset "
                             f"{self.rules.name!r} has {self.rules.action_space()}")
        if self.observation == "shots" and self.actions != "discrete":
            raise ValueError(f"observation='shots' describes the candidate shots: it needs actions='discrete', "
                             f"got {self.actions!r}")

    @property
    def _extended(self) -> bool:
        """The ruleset's raw observation carries the standard rules' extra values."""
        return bool(self.rules.extended_observation)

    # -- spaces ----------------------------------------------------------------------
    def observation_space(self) -> spaces.Space:
        if self.observation == "shots":
            base = spaces.Box(-1.0, 1.0, (self.candidates.n * N_FEATURES,), dtype=np.float32)
        elif self.observation == "canonical":
            base = canonical.observation_space()
        else:
            base = raw_codec.observation_space(self.rules.max_shots, self._extended)
        if self.actions != "discrete":
            return base
        return spaces.Dict({"observation": base,
                            "action_mask": spaces.Box(0, 1, (self.candidates.n,), dtype=np.int8)})

    def action_space(self) -> spaces.Space:
        if self.actions == "unit":
            return spaces.Box(-1.0, 1.0, (5,), dtype=np.float32)
        if self.actions == "discrete":
            return spaces.Discrete(self.candidates.n)
        return self.rules.action_space()

    # -- seeing ----------------------------------------------------------------------
    def observe(self, state: TableState, seat: int) -> Any:
        """What ``seat`` sees of ``state`` (``state.shooter`` when it acts)."""
        if self.observation == "shots":
            obs = self.candidates.features(state, self.rules).reshape(-1)  # the shooter's shots, as the mask
        elif self.observation == "canonical":
            obs = canonical.encode(state, seat, self.rules.max_shots)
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
    def to_action(self, action: Any, state: TableState) -> Any:
        """The environment action for a learner's action from ``state``.

        Raises:
            ValueError: a discrete index out of range, or a malformed continuous action.
        """
        if self.actions == "discrete":
            a = np.asarray(action)
            if a.size != 1 or not np.issubdtype(a.dtype, np.integer) or not 0 <= int(a) < self.candidates.n:
                raise ValueError(f"action: expected an integer in [0, {self.candidates.n}), got {action!r}")
            return self.candidates.shots(state, self.rules)[0][int(a)]
        if self.actions == "unit":
            space = self.rules.action_space()
            u = np.clip(parse_action(action), -1.0, 1.0)
            return space.low + (u + 1.0) / 2.0 * (space.high - space.low)
        return action
