"""Random drill tables and the noise schedule."""

import numpy as np
import pytest

from pool_marl import TableState
from pool_marl.curriculum import LinearSchedule, RandomLayout
from pool_marl.table_state import SOLIDS, STRIPES, Group


def test_layouts_are_seeded_valid_and_symmetric():
    gen = RandomLayout(n=(1, 5))
    a = gen(np.random.default_rng(4))
    assert a == gen(np.random.default_rng(4))
    for seed in range(20):
        layout = gen(np.random.default_rng(seed))
        TableState.from_layout(layout)  # on the surface, no overlaps
        solids = [b for b in layout if b in SOLIDS]
        stripes = [b for b in layout if b in STRIPES]
        assert 1 <= len(solids) <= 5 and len(solids) == len(stripes)
        assert "cue" in layout and "8" in layout


def test_groups_asymmetry_and_on_the_eight():
    layout = RandomLayout(n=0, opponent_n=4)(np.random.default_rng(0), (Group.STRIPE, Group.SOLID))
    state = TableState.from_layout(layout, groups=(Group.STRIPE, Group.SOLID))
    assert state.is_cleared(0) and len(state.remaining(Group.SOLID)) == 4 and state.on_table("8")
    no_eight = RandomLayout(n=2, opponent_n=1, eight=False)
    with pytest.raises(ValueError, match="eight"):
        RandomLayout(n=0, eight=False)
    assert "8" not in no_eight(np.random.default_rng(1))
    with pytest.raises(ValueError, match="opponent_n"):
        RandomLayout(opponent_n=(3, 9))


def test_linear_schedule():
    s = LinearSchedule(10, start=0.0, end=1.0)
    assert [s(k) for k in (0, 5, 10, 20)] == [0.0, 0.5, 1.0, 1.0]
