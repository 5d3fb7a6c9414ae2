"""The standard rules' action: a ``Dict`` of the five numbers, the cue ball's placement
(read only under ball in hand) and the called pocket (read only when shooting the 8)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import spaces

from pool_marl.action import HIGH, LOW, Action, parse_point, strike_values
from pool_marl.rules.standard.placement import SURFACE
from pool_marl.table_state import POCKET_IDS

KEYS = ("shot", "cue", "pocket")
"""The ``Dict`` action's keys."""


def action_space() -> spaces.Dict:
    (x0, x1), (y0, y1) = SURFACE
    return spaces.Dict({
        "shot": spaces.Box(LOW, HIGH, dtype=np.float64),
        "cue": spaces.Box(np.array([x0, y0]), np.array([x1, y1]), dtype=np.float64),
        "pocket": spaces.Discrete(len(POCKET_IDS)),
    })


def parse(action: Any) -> Action:
    """An :class:`Action` from a ``Dict`` action (``shot`` required, ``cue`` and
    ``pocket`` optional; ``pocket`` an index into ``POCKET_IDS`` or an id), an
    :class:`Action`, or five numbers. Raises ``ValueError`` naming the field."""
    if isinstance(action, Action):
        arr = strike_values(action)
        cue, pocket = action.cue, action.pocket
        if cue is not None:
            cue = parse_point(cue, "action.cue")
    elif isinstance(action, Mapping):
        unknown = [k for k in action if k not in KEYS]
        if unknown:
            raise ValueError(f"action: unknown keys {unknown} (use {KEYS})")
        if "shot" not in action:
            raise ValueError("action['shot']: missing (the five numbers V0, phi, theta, a, b)")
        arr = strike_values(action["shot"], "action['shot']")
        cue = action.get("cue")
        cue = None if cue is None else parse_point(cue, "action['cue']")
        pocket = action.get("pocket")
    else:
        arr, cue, pocket = strike_values(action), None, None
    return Action(*arr, cue=cue, pocket=pocket_id(pocket))


def pocket_id(pocket: Any) -> str | None:
    """A called pocket's id from an id or an index into ``POCKET_IDS`` (None: no call)."""
    if pocket is None:
        return None
    if isinstance(pocket, str):
        if pocket in POCKET_IDS:
            return pocket
    elif isinstance(pocket, (int, np.integer)) and not isinstance(pocket, (bool, np.bool_)):
        if 0 <= int(pocket) < len(POCKET_IDS):
            return POCKET_IDS[int(pocket)]
    elif isinstance(pocket, np.ndarray) and pocket.shape == () and np.issubdtype(pocket.dtype, np.integer):
        return pocket_id(int(pocket))
    raise ValueError(f"action['pocket']: unknown pocket {pocket!r} (use one of {POCKET_IDS} or its index 0-5)")
