"""``@pytest.mark.stock_bits``: a test that wants the compiled engine's floats equal to
stock pooltool's, bit for bit. It skips, with the reason, on a machine where one of
stock's own float paths rounds otherwise than the engine writes it out
(:func:`pool_marl.engine.float_paths.stock_agrees`): there stock differs, the engine
does not."""

from __future__ import annotations

import pytest


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item):
    if item.get_closest_marker("stock_bits"):
        from pool_marl.engine.float_paths import stock_agrees

        if (reason := stock_agrees()) is not None:
            pytest.skip(f"stock pooltool's floats differ here: {reason}")
