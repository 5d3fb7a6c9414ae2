"""A narrow speed-up of pooltool's per-event bookkeeping (not of its physics).

pooltool 0.6.0's ``CollisionCache.invalidate`` drops, after every event, the cached
collision times that involve the balls of that event. It tests every cached key with a
generic ``any(...)`` over index sets, which costs about 40 % of a full-rack break. The
replacement below deletes exactly the same keys (so the cache, and the dict order of what
is left, is the same) with one specialised comprehension per event type: about 4x less
time in that function. ``tests/pool_marl/test_pooltool_speedups.py`` proves the events of
hundreds of shots bit-identical to stock pooltool.

Installed when :mod:`pool_marl.physics` is imported; set ``POOL_MARL_STOCK_POOLTOOL=1``
to run stock pooltool, or call :func:`uninstall`.
"""

from __future__ import annotations

from pooltool.events.utils import event_type_to_ball_indices
from pooltool.evolution.event_based.cache import CollisionCache

STOCK_INVALIDATE = CollisionCache.invalidate


def _invalidate(self: CollisionCache, event) -> None:
    bad = {event.ids[i] for i in event_type_to_ball_indices[event.event_type]}
    for event_type, times in self.times.items():
        idx = event_type_to_ball_indices.get(event_type, ())
        if not idx:
            continue
        if len(idx) == 2:  # ball-ball: either ball
            dead = [k for k in times if k[0] in bad or k[1] in bad]
        else:
            (i,) = idx
            dead = [k for k in times if k[i] in bad]
        for k in dead:
            del times[k]


def install() -> None:
    CollisionCache.invalidate = _invalidate


def uninstall() -> None:
    CollisionCache.invalidate = STOCK_INVALIDATE


def installed() -> bool:
    return CollisionCache.invalidate is _invalidate
