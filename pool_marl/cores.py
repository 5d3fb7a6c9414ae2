"""How many things to run at once: the one reader of "parallel games / threads", so the
evaluator's workers and the batch's threads count cores alike.

>>> usable_cores() >= 1
True
>>> parallelism(3, "workers")
3
>>> parallelism(0, "threads")
Traceback (most recent call last):
...
ValueError: threads: expected a whole number >= 1 or None, got 0
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np


def usable_cores() -> int:
    """The cores this process may run on: its CPU affinity (a container's or
    ``taskset``'s limit), else ``os.cpu_count()``."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def parallelism(value: Any, name: str) -> int:
    """``value`` checked as a count of parallel workers or threads (None:
    :func:`usable_cores`); ``ValueError`` naming ``name`` otherwise."""
    if value is None:
        return usable_cores()
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name}: expected a whole number >= 1 or None, got {value!r}")
    return int(value)
