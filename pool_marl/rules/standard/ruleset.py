""":class:`Standard`: the standard rules behind the :class:`~pool_marl.rules.core.Ruleset`
protocol, built from the action, placement and judge modules beside it."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import attrs
import numpy as np
from gymnasium import spaces

from pool_marl.action import Action, check_bounds
from pool_marl.action import clip as clip_action
from pool_marl.physics import ShotEvents
from pool_marl.rules.core import ShotConstraints, ShotOutcome
from pool_marl.rules.standard import action as _action
from pool_marl.rules.standard import judge as _judge
from pool_marl.rules.standard import placement as _placement
from pool_marl.table_state import POCKET_IDS, BallInHand, TableState, rack

MAX_SHOTS = 200


@attrs.frozen
class Standard:
    """Standard (WPA-style) 8-ball (``pool_marl.rules.standard``).

    Attributes:
        max_shots: shots after which a game without a result is truncated (200).
    """

    max_shots: int = MAX_SHOTS
    name: str = "standard"
    extended_observation: bool = True

    # -- the game's start ------------------------------------------------------------
    def initial_state(self, rng: np.random.Generator, options: Mapping[str, Any]) -> TableState:
        """The rack, an open table, player_0 to break with the cue ball in hand in the
        kitchen (the cue's row holds where the rack put it until it is placed).

        ``options['layout']`` instead starts from a position (an open table, no break;
        ``options['ball_in_hand']`` ``"anywhere"`` / ``"kitchen"`` gives player_0 ball
        in hand). The classroom's ``group`` option is ignored: groups are decided by play.
        """
        layout = options.get("layout")
        if layout is None:
            return rack(rng, groups=(None, None), ball_in_hand=BallInHand.KITCHEN, break_shot=True, rules=self.name)
        if not isinstance(layout, Mapping):
            raise ValueError(f"layout must map ball ids to (x, y), got {type(layout).__name__}")
        in_hand = options.get("ball_in_hand")
        try:
            in_hand = None if in_hand is None else BallInHand(in_hand)
        except ValueError:
            raise ValueError(f"ball_in_hand must be 'anywhere' or 'kitchen', got {in_hand!r}") from None
        return TableState.from_layout(layout, groups=(None, None), ball_in_hand=in_hand, rules=self.name)

    # -- the action ------------------------------------------------------------------
    def action_space(self) -> spaces.Dict:
        return _action.action_space()

    def prepare(self, state: TableState, action: Any, *, clip: bool) -> tuple[TableState, Action]:
        """Validate the action; place the cue ball under ball in hand. The returned
        state has the cue at its placement (``ball_in_hand`` kept, to mark the shot);
        the returned action keeps the placement as asked and the call (on the 8 only).

        Raises:
            ValueError: a bad field (named); out-of-range shot numbers or an illegal
                placement unless ``clip`` (then clipped / moved to the nearest legal
                point); a missing placement under ball in hand or call on the 8.
        """
        asked = _action.parse(action)
        values = [asked.V0, asked.phi, asked.theta, asked.a, asked.b]
        if clip:
            values = clip_action(values)
        else:
            check_bounds(values)
        cue, pocket = None, None
        if state.ball_in_hand is not None:
            if asked.cue is None:
                raise ValueError(f"action['cue']: missing; ball in hand ({state.ball_in_hand}), place the cue ball (x, y)")
            cue = asked.cue
            state = _placement.place(state, cue, clip)
        if _judge.on_eight(state):
            if asked.pocket is None:
                raise ValueError(f"action['pocket']: missing; shooting the 8, call a pocket {POCKET_IDS}")
            pocket = asked.pocket
        return state, Action(*values, cue=cue, pocket=pocket)

    # -- what the next shot allows ---------------------------------------------------
    def constraints(self, state: TableState) -> ShotConstraints:
        """Ball in hand (kitchen on the break and after a foul on it, else anywhere),
        :meth:`legal_targets`, a called pocket (any of the six) on the 8, the break."""
        call = _judge.on_eight(state)
        return ShotConstraints(state.ball_in_hand, _placement.ball_in_hand_area(state), _judge.legal_targets(state),
                               call_required=call, pockets=POCKET_IDS if call else (), is_break=state.break_shot)

    def legal_targets(self, state: TableState) -> tuple[str, ...]:
        return _judge.legal_targets(state)

    # -- ball in hand ----------------------------------------------------------------
    def placement_problem(self, state: TableState, xy: tuple[float, float]) -> str | None:
        return _placement.placement_problem(state, xy)

    def nearest_placement(self, state: TableState, xy: tuple[float, float]) -> tuple[float, float]:
        return _placement.nearest_placement(state, xy)

    def place_cue(self, state: TableState, xy: Any, *, clip: bool) -> TableState:
        return _placement.place_cue(state, xy, clip=clip)

    def placement_grid(self, state: TableState, nx: int = 5, ny: int = 9) -> list[tuple[float, float]]:
        return _placement.placement_grid(state, nx, ny)

    # -- the judge -------------------------------------------------------------------
    def judge(self, state: TableState, shot: ShotEvents) -> ShotOutcome:
        return _judge.judge(state, shot, self.max_shots)
