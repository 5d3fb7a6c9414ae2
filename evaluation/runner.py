"""Run games on a backend: in this process, in a pool of worker processes, or on Ray.

A :class:`GameTask` holds everything one game needs (the players as registry specs, so
a worker builds its own; the seed; the seats and groups), and :func:`run_task` turns it
into a record. A game is a function of its task alone, so every backend gives the same
records (decision times aside) in whatever order the games finish.
"""

from __future__ import annotations

import contextlib
import json
import multiprocessing
import os
import signal
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

import attrs

import agents
from evaluation.game import DECISION_TIMEOUT, SEATS, forfeit, play_game, set_stall_guard, start_game

BACKENDS = ("serial", "process", "ray")


@attrs.frozen
class PlayerSpec:
    """A player as something any process can build: ``agents.make(spec, **params)``.

    Attributes:
        spec: a registry name (``"random"``, ``"new"``) or a ``module:Class`` path.
        params: keyword arguments for the player's constructor.
        label: the name in records and tables (default: ``spec``).
    """

    spec: str
    params: dict[str, Any] = attrs.field(factory=dict)
    label: str = attrs.field()

    @label.default
    def _label(self) -> str:
        return self.spec

    @classmethod
    def of(cls, player: str | PlayerSpec) -> PlayerSpec:
        return player if isinstance(player, PlayerSpec) else cls(player)

    def target(self) -> str:
        """The ``module:Class`` path, so worker processes need no runtime registration."""
        t = agents.REGISTRY.get(self.spec, self.spec)
        if callable(t):
            return f"{t.__module__}:{t.__qualname__}"
        return t

    def build(self, rules: str | None = None) -> agents.Policy:
        """The player, handed the game's ruleset (``rules``)."""
        return agents.make(self.target(), rules=rules, **self.params)

    def to_dict(self) -> dict[str, Any]:
        return {"spec": self.spec, "params": dict(self.params), "label": self.label}


@attrs.frozen
class GameTask:
    """One game to play.

    Attributes:
        key: which match the game belongs to (an output directory, a pair id).
        index: the game index within its match.
        seed: the game seed.
        players: the seat-ordered players (``player_0`` first, it breaks).
        group: ``player_0``'s group.
        noise, rules, layout, decision_timeout: as for :func:`evaluation.game.play_game`.
        meta: extras stored in the record (``game`` is always set to ``index``).
    """

    key: str
    index: int
    seed: int
    players: tuple[PlayerSpec, PlayerSpec]
    group: str
    noise: bool | float | dict = True
    rules: str = "classroom"
    layout: dict | None = None
    decision_timeout: float | None = DECISION_TIMEOUT
    meta: dict[str, Any] = attrs.field(factory=dict)


def run_task(task: GameTask) -> dict[str, Any]:
    """Play the task's game with freshly built players; the record as a dict.

    ``meta["timing"]`` holds the game's wall and CPU seconds and the worker's pid (the
    only fields, with the decision times, that differ between runs of the same game).
    """
    global _current
    _current = task
    t0, c0 = time.perf_counter(), time.process_time()
    policies = tuple(p.build(task.rules) for p in task.players)
    record = play_game(
        policies,  # type: ignore[arg-type]
        task.seed,
        group=task.group,
        noise=task.noise,
        rules=task.rules,
        layout=task.layout,
        meta={**task.meta, "game": task.index},
        decision_timeout=task.decision_timeout,
        names=(task.players[0].label, task.players[1].label),
    )
    record.meta["timing"] = {"wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0,
                             "pid": os.getpid()}
    return record.to_dict()


OnRecord = Callable[[GameTask, dict[str, Any]], None]


def run_tasks(
    tasks: Sequence[GameTask],
    on_record: OnRecord,
    *,
    backend: str = "process",
    workers: int | None = None,
    ray_address: str | None = None,
) -> None:
    """Play every task, calling ``on_record(task, record)`` in this process as each
    game finishes (in completion order).

    Args:
        backend: ``serial`` (this process), ``process`` (a pool of ``workers`` forked
            processes) or ``ray`` (Ray tasks; a local instance with ``workers`` CPUs,
            or the cluster at ``ray_address`` / ``$RAY_ADDRESS``).
        workers: parallel games (default: the number of cores).
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    workers = max(1, int(workers or os.cpu_count() or 1))
    if not tasks:
        return
    if backend == "serial":
        for t in tasks:
            on_record(t, run_task(t))
        return
    runs = _run_process_pool(tasks, workers) if backend == "process" else _run_ray(tasks, workers, ray_address)
    with contextlib.closing(runs):  # an error in on_record stops the workers too
        for t, rec in runs:
            on_record(t, rec)


STALL_GRACE = 5.0
"""Seconds past the decision limit after which a worker stuck in native code is ended
(its game is recorded as a timeout forfeit and the pool restarts)."""

_current: GameTask | None = None  # in a worker: the game being played
_guard_dir: Path | None = None  # in a worker: where it marks its decisions


def _mark_decision(seat: str, shot: int, seconds: float) -> None:
    """Worker side: say which decision is running, for the parent if we get killed."""
    if _guard_dir is not None and _current is not None:
        (_guard_dir / f"{os.getpid()}.json").write_text(json.dumps(
            {"key": _current.key, "index": _current.index, "seat": seat, "shot": shot, "limit": seconds}))


def _worker_init(guard_dir: str, grace: float) -> None:
    global _guard_dir
    # Ctrl-C goes to the whole process group: let the parent decide (it stops us).
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _guard_dir = Path(guard_dir)
    stall_file = open(_guard_dir / f"{os.getpid()}.stall", "w")  # noqa: SIM115 - open for the process' life
    set_stall_guard(_mark_decision, grace, stall_file)


def _mp_context() -> multiprocessing.context.BaseContext:
    """A fork server that has imported and warmed :mod:`evaluation.preload` (so each
    worker starts in milliseconds, from a clean single-threaded process); ``spawn``
    where there is no fork server (Windows)."""
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(["evaluation.preload"])
    return ctx


def _stop(pool: ProcessPoolExecutor) -> None:
    """Shut the pool down now, ending workers still in a game."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        p.terminate()
    for p in procs:
        p.join(timeout=5)


def _stalled(guard_dir: Path, remaining: dict[tuple[str, int], GameTask]) -> list[tuple[GameTask, dict]]:
    """Forfeit records for the games whose worker the stall watchdog ended."""
    out = []
    for stall in guard_dir.glob("*.stall"):
        text = stall.read_text(errors="replace")
        marker = stall.with_suffix(".json")
        if not text.strip() or not marker.exists():
            continue
        m = json.loads(marker.read_text())
        task = remaining.get((m["key"], m["index"]))
        if task is None:
            continue
        frames = [ln.strip() for ln in text.splitlines() if ln.strip().startswith("File ")]
        where = f"; stuck at {frames[0]}" if frames else ""
        reason = (f"decision did not return within {m['limit']:g} s + {STALL_GRACE:g} s grace "
                  f"(stuck outside Python: worker ended){where}")
        out.append((task, stalled_record(task, m["seat"], int(m["shot"]), reason)))
        stall.unlink()
        marker.unlink()
    return out


def stalled_record(task: GameTask, seat: str, shot: int, reason: str) -> dict[str, Any]:
    """The record of a game lost by a stall that ended its worker (its shots are lost)."""
    _, record = start_game(task.seed, group=task.group, noise=task.noise, rules=task.rules, layout=task.layout,
                           meta={**task.meta, "game": task.index},
                           names=(task.players[0].label, task.players[1].label))
    forfeit(record, SEATS.index(seat), "timeout", reason)
    record.forfeit.update(shot=shot, shots_lost=True)
    return record.to_dict()


def _run_process_pool(tasks: Sequence[GameTask], workers: int) -> Iterator[tuple[GameTask, dict]]:
    ctx = _mp_context()
    remaining = {(t.key, t.index): t for t in tasks}
    with tempfile.TemporaryDirectory(prefix="pool-arena-") as guard_dir:
        while remaining:
            pool = ProcessPoolExecutor(max_workers=min(workers, len(remaining)), mp_context=ctx,
                                       initializer=_worker_init, initargs=(guard_dir, STALL_GRACE))
            broken = False
            try:
                pending = {pool.submit(run_task, t): t for t in remaining.values()}
                while pending and not broken:
                    done, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in done:
                        t = pending.pop(fut)
                        try:
                            rec = fut.result()
                        except BrokenProcessPool:
                            broken = True
                            continue
                        del remaining[(t.key, t.index)]
                        yield t, rec
            except BaseException:  # incl. GeneratorExit from closing()
                # Interrupted or failed: stop the workers now; finished games are already saved.
                _stop(pool)
                raise
            if not broken:
                pool.shutdown(wait=True)
                break
            _stop(pool)
            lost = _stalled(Path(guard_dir), remaining)
            if not lost:
                raise RuntimeError("a worker process died (not a decision stall); finished games are saved, "
                                   "re-run the same command to resume")
            for t, rec in lost:
                del remaining[(t.key, t.index)]
                yield t, rec


def _run_ray(tasks: Sequence[GameTask], workers: int, address: str | None) -> Iterator[tuple[GameTask, dict]]:
    try:
        import ray
    except ImportError as e:
        raise RuntimeError("the ray backend needs Ray: `uv sync --extra ray` or `pip install .[ray]`") from e
    address = address or os.environ.get("RAY_ADDRESS")
    started = False
    if not ray.is_initialized():
        if address:
            ray.init(address=address)
        else:
            # Local workers see the modules this process sees (as the process pool's do).
            path = os.pathsep.join(p for p in sys.path if p)
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False,
                     runtime_env={"env_vars": {"PYTHONPATH": path}})
        started = True
    remote = ray.remote(num_cpus=1, max_retries=0)(run_task)
    pending = {remote.remote(t): t for t in tasks}
    try:
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                yield pending.pop(ref), ray.get(ref)
    except BaseException:
        for ref in pending:
            ray.cancel(ref, force=True)
        raise
    finally:
        if started:
            ray.shutdown()
