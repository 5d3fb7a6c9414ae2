"""One count of cores: the evaluator's workers and the batch's threads read the CPU
affinity through pool_marl.cores, and refuse a bad count alike."""

from __future__ import annotations

import os

import numpy as np
import pytest

from evaluation.runner import Runner
from pool_marl import batch, cores


def test_the_default_follows_the_cpu_affinity_not_the_machines_cores(monkeypatch):
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0}, raising=False)
    monkeypatch.setattr(os, "cpu_count", lambda: 8)
    assert cores.usable_cores() == 1
    assert Runner().workers == 1  # a process pinned to one core starts one worker
    assert batch.thread_count(None) == 1


def test_without_affinity_the_machines_cores(monkeypatch):
    def no_affinity(pid):
        raise OSError("not here")

    monkeypatch.setattr(os, "sched_getaffinity", no_affinity, raising=False)
    monkeypatch.setattr(os, "cpu_count", lambda: 3)
    assert Runner().workers == batch.thread_count(None) == 3


@pytest.mark.parametrize("value", [0, -2, 1.5, True, "2"])
def test_a_bad_count_is_refused_alike(value):
    with pytest.raises(ValueError, match="workers: expected a whole number >= 1"):
        Runner(workers=value)
    with pytest.raises(ValueError, match="threads: expected a whole number >= 1"):
        batch.thread_count(value)


def test_numpy_integers_count():
    assert cores.parallelism(np.int64(2), "threads") == 2 and Runner(workers=np.int64(2)).workers == 2
