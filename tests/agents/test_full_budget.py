"""Default-budget decisions on a full rack (slow: a few seconds to ~20 s each)."""

import pytest

import agents
from tests.agents.conftest import in_bounds, rack_obs


@pytest.mark.slow
@pytest.mark.parametrize("name", ["basic", "basic_pro", "new"])
def test_full_rack_default_budget(name):
    assert in_bounds(agents.make(name, seed=0).act(rack_obs(5)))
