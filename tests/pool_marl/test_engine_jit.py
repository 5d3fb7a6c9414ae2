"""The engine's numba helpers of its own (not pooltool's physics): the views without
reference counts that the event loop works on."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from pool_marl.engine.jit import unowned


@njit
def _through(a):
    u = unowned(a)
    u[0, 1] = 7.0  # a write through the view lands in the owner's memory
    return u[1].sum(), u.shape


def test_unowned_is_the_same_memory():
    a = np.arange(6.0).reshape(2, 3)
    total, shape = _through(a)
    assert a[0, 1] == 7.0 and total == 3.0 + 4.0 + 5.0 and shape == (2, 3)


def test_unowned_refuses_a_strided_array():
    with pytest.raises(ValueError, match="C-contiguous"):
        _through(np.arange(12.0).reshape(2, 6)[:, ::2])
