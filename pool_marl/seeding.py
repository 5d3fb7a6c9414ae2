"""Seeds derived from seeds: one game of a match, one seat of a game, one stage of a run."""

from __future__ import annotations

import numpy as np


def derive_seed(*keys: int) -> int:
    """A 32-bit seed from integer keys (e.g. ``(match_seed, game_index)``): numpy's
    ``SeedSequence`` of the keys, so nearby keys give unrelated seeds."""
    return int(np.random.SeedSequence([int(k) for k in keys]).generate_state(1)[0])
