"""Many independent shots in one call: :func:`simulate_batch`, the batch form of
:func:`pool_marl.shot.simulate_and_judge`.

A pool of threads (the caller's among them) plays the shots in chunks. A thread
prepares its chunk's shots as it takes the chunk, one thread at a time and in shot
order, so a generator shared by the shots gives each the draws the serial loop would;
it does so while the other threads' compiled loops run (they release the GIL), and then
plays its chunk in one compiled call and reads and judges each shot while the others
run theirs. A shot the compiled loop hands to stock pooltool runs afterwards in the
caller's thread. The outcomes come back in order, equal to one call each: a shot's
result depends on its own input only.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np

from pool_marl import jit_cache
from pool_marl.cores import parallelism, thread_share
from pool_marl.engine import shot as compiled
from pool_marl.noise import NoiseModel
from pool_marl.physics import MAX_EVENTS, compiled_logs, engine_name, noisy, read_events, shot_events
from pool_marl.rules import Ruleset, ShotOutcome
from pool_marl.shot import rules_for, simulate_and_judge
from pool_marl.table_state import TableState

Noise = NoiseModel | bool | float | dict | None


def default_threads() -> int:
    """This process's share of the cores (:func:`pool_marl.cores.thread_share`: every core
    it may run on, unless the process that started it gave it fewer)."""
    return thread_share()


def thread_count(threads: int | None) -> int:
    """``threads`` checked (None: :func:`default_threads`)."""
    return default_threads() if threads is None else parallelism(threads, "threads")


def _per_shot(value: Any, n: int, name: str) -> list:
    """``value`` for every shot: a list or tuple of ``n``, else one shared value."""
    if not isinstance(value, (list, tuple)):
        return [value] * n
    if len(value) != n:
        raise ValueError(f"{name}: {len(value)} given for {n} shots")
    return list(value)


def simulate_batch(
    states: TableState | Sequence[TableState],
    actions: Sequence[Any],
    *,
    rules: str | Ruleset | None | Sequence[str | Ruleset | None] = None,
    rng: np.random.Generator | Sequence[np.random.Generator | None] | None = None,
    noise: Noise | Sequence[Noise] = None,
    max_events: int = MAX_EVENTS,
    threads: int | None = None,
    engine: str | None = None,
) -> list[ShotOutcome]:
    """``[simulate_and_judge(s, a, rules=rules, rng=r, noise=z, max_events=max_events)
    for each shot]``, the shots played on ``threads`` threads.

    Args:
        states: the table of every shot (a list or tuple), or one table for all.
        actions: one action a shot (as ``simulate_and_judge`` takes them; clipped).
        rules: the ruleset (name or object), or a list of one a shot; None: each
            state's own.
        rng: the noise's generator: one shared by the shots (drawn in shot order, as the
            serial loop draws), or a list of one a shot (None for a shot without noise).
        noise: the noise (a :class:`NoiseModel` or a spec), or a list of one a shot.
        threads: threads playing the shots (None: the process's cores); 1 plays them on
            the caller's thread, :data:`ONE_THREAD_CHUNK` a compiled call. Any count
            gives the same outcomes.
        engine: the physics engine (``physics.ENGINES``); stock pooltool plays the
            serial loop itself (as does a batch of one shot).

    Raises the error the serial loop meets first (a refused action, noise without a
    rng, a shot's own code), once the threads have stopped: no shot after a refused one
    is played.
    """
    actions = list(actions)
    n = len(actions)
    states = _per_shot(states, n, "states")
    rules = _per_shot(rules, n, "rules")
    rngs = _per_shot(rng, n, "rng")
    noises = _per_shot(noise, n, "noise")
    threads = thread_count(threads)
    engine = engine_name(engine)
    if engine != "compiled" or n <= 1:
        return [simulate_and_judge(states[i], actions[i], rules=rules[i], rng=rngs[i], noise=noises[i],
                                   max_events=max_events, engine=engine) for i in range(n)]
    shots: list = []  # (ruleset, prepared state, requested strike, played strike), in order
    chunks = _Chunks(n, threads)
    resolved: dict = {}  # rules_for by (the rules given, the state's rules): checked once
    taking = threading.Lock()
    refused: list = []  # the error preparing a shot raised: preparing stops there
    played: dict[int, list] = {}  # a chunk's first shot: its outcomes (or reasons to run on stock)
    failed: dict[int, BaseException] = {}  # a chunk's first shot: the error it met first

    def take() -> tuple[int, int, int] | None:
        """The next chunk ``(lo, ready, hi)`` for the thread that comes free, its shots
        prepared and their noise drawn, one thread at a time and in shot order (while
        the other threads' compiled loops run); ``ready < hi`` once a shot is refused;
        None when no shot is left."""
        with taking:
            lo = chunks.next
            if lo >= n or refused:
                return None
            hi = chunks.next = lo + chunks.size(lo)
            for i in range(lo, hi):
                try:
                    given, state = rules[i], states[i]
                    key = (given if given is None or isinstance(given, str) else id(given), state.rules)
                    ruleset = resolved.get(key)
                    if ruleset is None:
                        ruleset = resolved[key] = rules_for(state, given)
                    state, strike = ruleset.prepare(state, actions[i], clip=True)
                    z = noises[i]
                    shots.append((ruleset, state, strike, strike if z is None else noisy(strike, rngs[i], z)))
                except Exception as e:  # noqa: BLE001  raised by this chunk, after its earlier shots
                    refused.append(e)
                    return lo, i, hi
            return lo, hi, hi

    def play(lo: int, hi: int) -> list:
        """Shots ``lo`` to ``hi``: the compiled loop for all of them in one call without
        the GIL, then each log read and judged (the compiled loop's reason for a shot
        stock pooltool must run)."""
        t = time.perf_counter()
        mine = shots[lo:hi]
        logs = compiled_logs([x[1] for x in mine], [x[3] for x in mine], max_events)
        out, error = [], None
        for (ruleset, state, strike, played_), log in zip(mine, logs):
            try:
                out.append(log if isinstance(log, str) else
                           ruleset.judge(state, read_events(state, played_, log, max_events, requested=strike)))
            except Exception as e:  # noqa: BLE001  every shot judged (as on any chunking); the first error raised
                error = error or e
                out.append(None)
        chunks.timed(hi - lo, time.perf_counter() - t)
        if error is not None:
            raise error
        return out

    def work(stop: threading.Event) -> None:
        """A thread's part: chunks taken and played until none is left (or ``stop``);
        the error of a chunk is kept by its first shot, as the serial loop meets it
        (a refused shot's once the shots before it are judged)."""
        while not stop.is_set() and (taken := take()) is not None:
            lo, ready, hi = taken
            try:
                if ready > lo:
                    played[lo] = play(lo, ready)
                if ready < hi:
                    raise refused[0]
            except Exception as e:  # noqa: BLE001  re-raised in the caller, in shot order
                failed[lo] = e

    jit_cache.notice_once()
    with compiled.collector_paused():
        _run_threads(work, min(threads, n))  # no more threads than shots: the rest would find no chunk
        if failed:
            raise failed[min(failed)]
        out = [x for lo in sorted(played) for x in played[lo]]
        handed = [i for i, outcome in enumerate(out) if isinstance(outcome, str)]
        compiled.STATS["compiled"] += n - len(handed)
        for i in handed:  # the serial path: stock pooltool (counted), or its error
            ruleset, state, strike, played_ = shots[i]
            out[i] = ruleset.judge(state, shot_events(state, played_, strike, max_events, engine, log=out[i])[0])
    return out


MIN_CHUNK_S = 500e-6
"""The least time a chunk of shots should take to play (at the pace of the chunks
played so far): a chunk's fixed Python and each hand-over of the GIL between threads
cost tens of microseconds, which shots of few events would otherwise pay every shot
or two."""


ONE_THREAD_CHUNK = 64
"""The shots of one compiled call when a batch plays on one thread."""


class _Chunks:
    """The chunks a batch's shots are played in, in shot order, taken by the threads as
    they come free: each a quarter of a thread's share of the shots left (at most 16,
    at least 1), so chunks shrink towards the end, yet no shorter than
    :data:`MIN_CHUNK_S` at the pace measured so far. Shots differ widely in length and
    nothing tells which will be long; small last chunks keep one thread from finishing
    a long chunk alone while the others wait, and one call a chunk keeps the Python per
    call small. The sizes depend on the pace, the outcomes do not."""

    def __init__(self, n: int, threads: int) -> None:
        self.n, self.threads, self.next = n, threads, 0
        self._shots, self._seconds = 0, 0.0

    def size(self, lo: int) -> int:
        """The size of the chunk starting at shot ``lo``."""
        left = self.n - lo
        if self.threads == 1:  # no thread to balance with: as few calls as the memory of the logs allows
            return min(left, ONE_THREAD_CHUNK)
        size = max(1, min(16, -(-left // (4 * self.threads))))
        if self._shots and self._seconds > 0:
            size = max(size, math.ceil(MIN_CHUNK_S * self._shots / self._seconds))
        return min(size, left)

    def timed(self, shots: int, seconds: float) -> None:
        """``shots`` were played in ``seconds``."""
        self._shots += shots
        self._seconds += seconds


_POOLS: dict[int, ThreadPoolExecutor] = {}
_POOLS_LOCK = threading.Lock()


def _pool(workers: int) -> ThreadPoolExecutor:
    """The process's pool of ``workers`` threads (made once, reused by every batch)."""
    with _POOLS_LOCK:
        pool = _POOLS.get(workers)
        if pool is None:
            pool = _POOLS[workers] = ThreadPoolExecutor(workers, thread_name_prefix="pool-marl-batch")
        return pool


def _run_threads(work, threads: int) -> None:
    """``work(stop)`` on ``threads`` threads at once (the caller's among them) until
    each returns. ``stop`` (a ``threading.Event``) is set once the caller's own returns
    or is interrupted (e.g. a decision alarm), so the others take no new work; an
    error escaping a ``work`` is raised once all have stopped."""
    stop = threading.Event()
    workers = threads - 1
    futures = [_pool(workers).submit(work, stop) for _ in range(workers)] if workers else []
    try:
        work(stop)
    finally:
        stop.set()
        for f in futures:
            f.result()
