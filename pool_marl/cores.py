"""How many things to run at once: the one reader of "parallel games / threads", so the
evaluator's workers and the batch's threads count cores alike.

A process that runs several game processes at once gives each its share of the cores
for their batch threads (:data:`THREADS`, :func:`share`): two workers on two cores play
on one thread each instead of four threads on two cores.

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


THREADS = "POOL_MARL_THREADS"
"""The environment variable holding a process's threads for its batch calls (its share
of the cores, set by the parent that started it beside others); unset: every usable core."""


def thread_share() -> int:
    """The threads a batch call of this process uses when none are given: :data:`THREADS`
    if set (at most :func:`usable_cores`), else :func:`usable_cores`."""
    value = os.environ.get(THREADS, "")
    if not value:
        return usable_cores()
    if not value.isdigit() or int(value) < 1:
        raise ValueError(f"{THREADS}: expected a whole number >= 1, got {value!r}")
    return min(int(value), usable_cores())


def share(workers: int) -> int:
    """The threads each of ``workers`` processes started at once by this one may use."""
    return max(1, thread_share() // workers)


def set_threads(n: int) -> None:
    """Set this process's (and its future children's) batch threads to ``n``: what a
    worker process runs first, with its :func:`share`."""
    os.environ[THREADS] = str(n)


def parallelism(value: Any, name: str) -> int:
    """``value`` checked as a count of parallel workers or threads (None:
    :func:`usable_cores`); ``ValueError`` naming ``name`` otherwise."""
    if value is None:
        return usable_cores()
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name}: expected a whole number >= 1 or None, got {value!r}")
    return int(value)
