"""An asynchronous collector: environments step in worker processes, each at its own
pace, and the learner takes transitions as they arrive.

A lockstep vector environment (``gymnasium.vector.AsyncVectorEnv``) waits at every step
for its slowest shot, and a shot's simulation time is long-tailed (a break, or a shot
whose balls roll for long, costs 25 times the median); here no worker waits for another.
Workers send transitions in small chunks (at most ``chunk`` of them, or whatever
``max_delay`` seconds gathered), so the learner's process spends little time receiving.

>>> with AsyncCollector([make_env, make_env], policy, seed=0) as c:   # doctest: +SKIP
...     batch = c.collect(256)            # transitions from both workers, in arrival order
...     c.set_policy(new_policy)          # workers switch at their next step
"""

from __future__ import annotations

import collections
import multiprocessing
import queue as queue_mod
import time
from collections.abc import Callable, Sequence
from typing import Any

import attrs
import numpy as np


@attrs.frozen
class Transition:
    """One learner step of one worker.

    Attributes:
        worker: which worker. observation: what the policy saw. action: what it chose.
        reward, terminated, truncated: the step's result. info: the step's info.
        policy_version: how many ``set_policy`` calls the worker had seen.
    """

    worker: int
    observation: Any
    action: Any
    reward: float
    terminated: bool
    truncated: bool
    info: dict[str, Any]
    policy_version: int


def _worker(index: int, env_fn: Callable[[], Any], policy: Callable[[Any], Any], seed: int,
            out: Any, inbox: Any, stop: Any, chunk: int, max_delay: float) -> None:
    import signal

    import pool_marl  # noqa: F401  (registers the Gymnasium ids a factory may name)

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides
    env = env_fn()
    obs, _ = env.reset(seed=seed)
    version = 0
    pending: list[Transition] = []
    started = 0.0
    while not stop.is_set():
        while inbox.poll():
            policy = inbox.recv()
            version += 1
        action = policy(obs)
        nxt, reward, term, trunc, info = env.step(action)
        if not pending:
            started = time.monotonic()
        pending.append(Transition(index, obs, action, float(reward), bool(term), bool(trunc), info, version))
        if len(pending) >= chunk or time.monotonic() - started >= max_delay:
            while not stop.is_set():
                try:
                    out.put(pending, timeout=0.2)
                    break
                except queue_mod.Full:
                    continue
            pending = []
        obs = env.reset()[0] if term or trunc else nxt
    env.close()


class AsyncCollector:
    """Worker processes stepping ``env_fns`` with ``policy`` (a picklable callable
    ``observation -> action``).

    Args:
        env_fns: one environment factory per worker (picklable: module-level functions
            or ``functools.partial``).
        policy: the acting policy, sent to every worker.
        seed: worker ``i`` resets with ``seed + i``.
        buffer: transitions held before workers pause (about; counted in chunks).
        chunk: transitions a worker sends at once, at most.
        max_delay: seconds a worker holds a transition back, at most, to fill a chunk.
    """

    def __init__(self, env_fns: Sequence[Callable[[], Any]], policy: Callable[[Any], Any], *, seed: int = 0,
                 buffer: int = 1024, chunk: int = 16, max_delay: float = 0.05):
        if chunk < 1 or max_delay < 0:
            raise ValueError(f"collector: chunk must be >= 1 and max_delay >= 0 (got {chunk}, {max_delay})")
        ctx = multiprocessing.get_context("forkserver" if "forkserver" in multiprocessing.get_all_start_methods()
                                          else "spawn")
        self.queue = ctx.Queue(maxsize=max(1, buffer // chunk))
        self.ready: collections.deque[Transition] = collections.deque()
        self.stop = ctx.Event()
        self.pipes = []
        self.procs = []
        for i, fn in enumerate(env_fns):
            parent, child = ctx.Pipe()
            p = ctx.Process(target=_worker, args=(i, fn, policy, seed + i, self.queue, child, self.stop,
                                                   chunk, max_delay), daemon=True)
            p.start()
            self.pipes.append(parent)
            self.procs.append(p)

    def set_policy(self, policy: Callable[[Any], Any]) -> None:
        """Every worker acts with ``policy`` from its next step on."""
        for pipe in self.pipes:
            pipe.send(policy)

    def collect(self, n: int, timeout: float = 600.0) -> list[Transition]:
        """The next ``n`` transitions, from whichever workers deliver first."""
        while len(self.ready) < n:
            try:
                self.ready.extend(self.queue.get(timeout=timeout))
            except queue_mod.Empty:
                dead = [i for i, p in enumerate(self.procs) if not p.is_alive()]
                raise RuntimeError(f"collector: no transition in {timeout:g} s (dead workers: {dead})") from None
        return [self.ready.popleft() for _ in range(n)]

    def close(self) -> None:
        self.stop.set()
        try:
            while True:
                self.queue.get_nowait()
        except (queue_mod.Empty, OSError, ValueError):
            pass
        for p in self.procs:
            p.join(timeout=5)
            if p.is_alive():
                p.terminate()
                p.join(timeout=5)
        self.queue.close()

    def __enter__(self) -> AsyncCollector:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


class UniformPolicy:
    """Uniform actions from a space (picklable; for benchmarks and tests)."""

    def __init__(self, space: Any, seed: int = 0):
        self.space = space
        self.rng = np.random.default_rng(seed)

    def __call__(self, observation: Any) -> Any:
        return self.rng.uniform(self.space.low, self.space.high).astype(self.space.dtype)
