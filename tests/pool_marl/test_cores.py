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


def test_a_parent_gives_its_workers_a_share_of_the_threads(monkeypatch):
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1, 2, 3}, raising=False)
    monkeypatch.delenv(cores.THREADS, raising=False)
    assert batch.thread_count(None) == 4 and cores.share(2) == 2 and cores.share(3) == 1 and cores.share(8) == 1
    monkeypatch.setenv(cores.THREADS, "2")
    assert batch.thread_count(None) == 2 and cores.share(2) == 1
    assert Runner().workers == 4  # the share is for threads; workers still count the cores
    monkeypatch.setenv(cores.THREADS, "16")
    assert batch.thread_count(None) == 4  # never more than the cores
    assert batch.thread_count(3) == 3  # a count given wins


@pytest.mark.parametrize("value", ["0", "two", "-1", "1.5"])
def test_a_bad_share_is_one_line(monkeypatch, value):
    monkeypatch.setenv(cores.THREADS, value)
    with pytest.raises(ValueError, match=f"POOL_MARL_THREADS: expected a whole number >= 1, got '{value}'"):
        batch.thread_count(None)
