"""Run games: in guarded worker processes (one or more), on Ray, or in this process.

A :class:`GameTask` holds everything one game needs (the players as registry specs, so
a worker builds its own; the seed; the seats, groups and settings), and
:func:`run_task` turns it into a record. A game is a function of its task alone, so
every backend gives the same records (decision times aside) in whatever order the
games finish.

Backends (:class:`Runner`):

- ``process`` (the default, ``--workers 1`` included): each game runs in a guarded
  worker process (see :mod:`evaluation.deadline`). Whatever a player does, its game
  ends with a record: an exception, ``SystemExit`` or ``KeyboardInterrupt`` in
  ``act`` forfeits inside the worker; a worker that dies (``os._exit``, a crash, a kill,
  the native-stall watchdog) is replaced and its game recorded as a forfeit of the seat
  that was deciding, so a rerun never dies on the same game again.
- ``ray``: Ray tasks, spread over the cluster's nodes, each playing its game in such a
  guarded worker on its node (whose id the record keeps in ``meta.timing.node``).
- ``serial``: in this process, for debugging: the alarm bounds decisions, but a player
  calling ``os._exit`` or stuck in native code takes the run down with it.

Where the players run (:class:`~evaluation.sandbox.Isolation`, ``Runner(isolation=...)``):
``none`` (the default of this Python API) builds Python players in the worker, next to
the environment and the judge: a trust choice, for one's own players and training.
Any other mode (``auto``, the ``pool-arena`` default) runs every player in a process of
its own behind the engine protocol (:mod:`evaluation.remote`), so nothing a player
does can reach the judge, the records or the other game; ``exec:`` players always run
so. In-memory player objects always play in the worker.

Tasks are taken from their iterator only as workers free up, so a huge match starts
at once.
"""

from __future__ import annotations

import atexit
import contextlib
import json
import multiprocessing
import multiprocessing.connection
import os
import pickle
import shutil
import signal
import sys
import tempfile
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

import attrs

from evaluation import deadline, sandbox, zygote
from evaluation.config import GameTask, PlayerSpec
from evaluation.deadline import Board, decision, guard_worker
from evaluation.game import SEATS, failure_of, forfeit, play_game, start_game
from evaluation.remote import RemotePlayer, write_log
from evaluation.sandbox import Isolation
from pool_marl import cores
from pool_marl.cores import parallelism
from pool_marl.records import GameRecord

BACKENDS = ("serial", "process", "ray")

OnRecord = Callable[[GameTask, GameRecord], None]


def _workers(value: int | None) -> int:
    return parallelism(value, "workers")


def _isolation(value: str | Isolation) -> Isolation:
    return value if isinstance(value, Isolation) else Isolation(value)


def _backend(value: str) -> str:
    if value not in BACKENDS:
        raise ValueError(f"backend: one of {BACKENDS}, got {value!r}")
    return value


@attrs.frozen
class Runner:
    """Where and how wide games are played (see the module docstring).

    Attributes:
        workers: parallel games (default: the cores this process may run on, its CPU affinity).
        backend: ``process`` (default), ``ray`` or ``serial``.
        ray_address: a Ray cluster (default: ``$RAY_ADDRESS``, else a local instance).
        isolation: where players run (see the module docstring): a mode of
            :data:`evaluation.sandbox.MODES` or an :class:`Isolation` (with a memory cap).
    """

    workers: int = attrs.field(default=None, converter=_workers)
    backend: str = attrs.field(default="process", converter=_backend)
    ray_address: str | None = None
    isolation: Isolation = attrs.field(default="none", converter=_isolation)

    def run(self, tasks: Iterable[GameTask], on_record: OnRecord) -> None:
        """Play every task, calling ``on_record(task, record)`` in this process as each
        game finishes (in completion order)."""
        self.isolation.check()
        tasks = (attrs.evolve(t, isolation=self.isolation) for t in tasks)
        if self.backend == "serial":
            for t in tasks:
                on_record(t, run_task(t))
            return
        runs = (_run_guarded(_sendable(tasks), self.workers) if self.backend == "process"
                else _run_ray(_sendable(tasks), self.workers, self.ray_address))
        with contextlib.closing(runs):  # an error in on_record stops the workers too
            for t, rec in runs:
                on_record(t, rec)


def _sendable(tasks: Iterable[GameTask]) -> Iterator[GameTask]:
    """The tasks, checking that in-memory players can be sent to worker processes."""
    checked: set[int] = set()
    for t in tasks:
        for p in t.players:
            if p.obj is not None and id(p.obj) not in checked:
                try:
                    pickle.dumps(p.obj)
                except Exception as e:  # noqa: BLE001 - any pickling failure
                    raise ValueError(f"players: {p.label!r} is an in-memory object that cannot be sent to worker "
                                     f"processes ({type(e).__name__}: {e}); use Runner(backend='serial')") from None
                checked.add(id(p.obj))
        yield t


def host_command(spec: PlayerSpec, rules: str) -> list[str]:
    """The command that runs a Python player behind the engine protocol."""
    return [sys.executable, "-m", "evaluation.player_host", spec.target(), "--params", json.dumps(spec.params),
            "--rules", rules]


def _build(spec: PlayerSpec, seat: int, task: GameTask) -> Any:
    """The player of ``seat``: a started :class:`RemotePlayer`, or an in-process one."""
    if spec.is_exec or (task.isolation.isolated and spec.obj is None):
        argv = spec.command() if spec.is_exec else host_command(spec, task.settings.game.rules_name)
        protect = [] if task.log_dir is None else [str(Path(task.log_dir).parent)]
        player = RemotePlayer(argv, seat, task.settings, task.isolation, spec.label, protect)
        try:
            player.start()
        except BaseException:
            player.close()
            raise
        return player
    with decision(seat, 0, task.settings.decision_timeout):
        return spec.build(task.settings.game.rules_name)


def run_task(task: GameTask) -> GameRecord:
    """Play the task's game with freshly built players; its record.

    Building a player counts as its first decision: if it raises or runs out of time
    (a player process: its start, within ``task.isolation.startup_timeout``), the
    player forfeits. A player process ends with its game; what it wrote to stderr goes
    to ``task.log_dir``. ``meta["timing"]`` holds the game's wall and CPU seconds and
    the worker's pid (the only fields, with the decision times, that differ between
    runs of the same game).
    """
    t0, c0 = time.perf_counter(), time.process_time()
    meta = {**task.meta, "game": task.index}
    policies: list[Any] = []
    record = None
    try:
        for seat, spec in enumerate(task.players):
            tb = time.perf_counter()
            try:
                policies.append(_build(spec, seat, task))
            except BaseException as e:  # noqa: BLE001 - the player's failure, not the run's
                kind, reason = failure_of(e, time.perf_counter() - tb, task.settings.decision_timeout)
                _, record = start_game(task.seed, task.settings, group=task.group, meta=meta, names=task.labels)
                forfeit(record, seat, kind, f"build: {reason}")
                break
        else:
            record = play_game(tuple(policies), task.seed, task.settings, group=task.group, meta=meta,  # type: ignore[arg-type]
                               names=task.labels)
    finally:
        for seat, p in enumerate(policies):
            if isinstance(p, RemotePlayer):
                p.close(record)
                if task.log_dir is not None:
                    write_log(task.log_dir, task.index, SEATS[seat], p.name, p.log())
    record.meta["timing"] = {"wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0,
                             "pid": os.getpid()}
    return record


def lost_record(task: GameTask, board: dict[str, Any], exitcode: int | None, stall: str,
                grace: float) -> GameRecord:
    """The record of a game whose worker process ended (its shots are lost): a forfeit
    of the seat that was deciding (see :mod:`evaluation.deadline`)."""
    seat, elapsed, limit = board["seat"], board["elapsed"], board["limit"]
    if exitcode is None:
        how = "it stopped answering"
    elif exitcode < 0:
        how = f"killed by {signal.Signals(-exitcode).name}"
    else:
        how = f"exit code {exitcode}"
    if stall.strip():
        frames = [ln.strip() for ln in stall.splitlines() if ln.strip().startswith("File ")]
        where = f"; stuck at {frames[0]}" if frames else ""
        kind = "timeout"
        reason = (f"decision did not return: ended after {elapsed:.3g} s (limit {limit:g} s + {grace:g} s grace), "
                  f"stuck outside Python{where}")
    elif board["deciding"]:
        kind, reason = "crash", f"the worker process ended during the decision after {elapsed:.3g} s ({how})"
    else:
        kind, reason = "crash", f"the worker process ended outside the players' decisions, in this seat's turn ({how})"
    _, record = start_game(task.seed, task.settings, group=task.group, meta={**task.meta, "game": task.index},
                           names=task.labels)
    forfeit(record, seat, kind, reason, shot=board["shot"], shots_lost=True)
    return record


def _worker_main(conn: Any, cells: Any, stall_path: str, grace: float, threads: int) -> None:
    """A guarded worker: play the tasks it is sent until told to stop, its players'
    batch calls on ``threads`` threads (its share of the cores)."""
    cores.set_threads(threads)
    guard_worker(Board(cells), open(stall_path, "w"), grace)  # noqa: SIM115 - open for the process' life
    sandbox.become_subreaper()  # a player's orphans come back here, to be ended with its game
    while True:
        try:
            task = conn.recv()
        except EOFError:  # the parent is gone (a Ray process ended): nobody reads the stall file now
            with contextlib.suppress(OSError):
                os.unlink(stall_path)
                os.rmdir(os.path.dirname(stall_path))  # a kept worker's own folder (others hold more: left)
            return
        if task is None:
            return
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # again: a player of the last game may have changed it
        try:
            out: tuple[str, Any] = ("record", run_task(task))
        except BaseException:  # noqa: BLE001 - a bug of ours: say it, do not forfeit
            out = ("bug", traceback.format_exc())
        sandbox.kill_children(spare=zygote.pids())  # every other child is a player's: none outlives its game
        conn.send(out)


def _mp_context() -> multiprocessing.context.BaseContext:
    """A fork server that has imported and warmed :mod:`evaluation.preload` (so each
    worker starts in milliseconds, from a clean single-threaded process); ``spawn``
    where there is no fork server (Windows)."""
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(["evaluation.preload"])
    return ctx


class _Worker:
    """The parent's handle on one guarded worker process."""

    def __init__(self, ctx: Any, folder: Path, n: int, threads: int):
        self.board = Board(ctx.Array("d", 5, lock=False))
        self.stall = folder / f"{n}.stall"
        self.grace = deadline.STALL_GRACE
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_worker_main, args=(child, self.board.cells, str(self.stall), self.grace,
                                                           threads), daemon=True)
        self.proc.start()
        child.close()
        self.task: GameTask | None = None

    def start(self, task: GameTask) -> None:
        self.board.cells[:] = [0.0] * 5
        self.task = task
        self.conn.send(task)

    def result(self) -> tuple[str, Any] | None:
        """The worker's answer, or None if it died."""
        try:
            if self.conn.poll():
                return self.conn.recv()
        except (EOFError, OSError):
            pass
        return None

    def lost(self) -> GameRecord:
        self.proc.join(timeout=5)
        stall = self.stall.read_text(errors="replace") if self.stall.exists() else ""
        return lost_record(self.task, self.board.read(), self.proc.exitcode, stall, self.grace)

    def stop(self) -> None:
        with contextlib.suppress(OSError, ValueError):
            if self.task is None and self.proc.is_alive():
                self.conn.send(None)
        self.proc.join(timeout=0.5 if self.task is None else 0)
        if self.proc.is_alive():
            self.proc.terminate()
            self.proc.join(timeout=5)
        if self.proc.is_alive():
            self.proc.kill()
            self.proc.join()
        self.conn.close()


def _run_guarded(tasks: Iterator[GameTask], workers: int) -> Iterator[tuple[GameTask, GameRecord]]:
    """Play ``tasks`` on up to ``workers`` guarded worker processes (see the module
    docstring); yields ``(task, record)`` as games finish."""
    ctx = _mp_context()
    with tempfile.TemporaryDirectory(prefix="pool-arena-", ignore_cleanup_errors=True) as tmp:
        pool: list[_Worker] = []
        started = 0
        try:
            while True:
                for w in pool:  # idle workers take the next tasks
                    if w.task is None and (t := next(tasks, None)) is not None:
                        w.start(t)
                while len(pool) < workers and (t := next(tasks, None)) is not None:
                    pool.append(_Worker(ctx, Path(tmp), started, cores.share(workers)))
                    started += 1
                    pool[-1].start(t)
                busy = [w for w in pool if w.task is not None]
                if not busy:
                    return
                ready = set(multiprocessing.connection.wait([w.conn for w in busy] + [w.proc.sentinel for w in busy]))
                for w in busy:
                    if w.conn not in ready and w.proc.sentinel not in ready:
                        continue
                    task, record, alive = _collect(w)
                    if not alive:
                        pool.remove(w)
                    yield task, record
        finally:
            for w in pool:
                w.stop()


def _collect(w: _Worker) -> tuple[GameTask, GameRecord, bool]:
    """The task worker ``w`` has just ended (it answered or died), its record, and
    whether ``w`` lives on: a worker that died is stopped, its game a forfeit."""
    task, answer = w.task, w.result()
    if answer is None:  # the worker is gone: its game is a forfeit
        record = w.lost()
        w.task = None
        w.stop()
        return task, record, False
    w.task = None
    kind, value = answer
    if kind == "bug":
        raise RuntimeError(f"game {task.index} of {task.key} failed in the evaluator (not a player's fault):\n{value}")
    return task, value, True


_KEPT: list[_Worker] = []
"""This process' guarded worker of :func:`kept_game` (a Ray worker process'), kept for
its next games: as a process backend's worker does, it starts once (its imports, its
players' zygote) and plays game after game."""


def _drop_kept() -> None:
    for w in _KEPT:
        w.stop()
        shutil.rmtree(w.stall.parent, ignore_errors=True)
    _KEPT.clear()


atexit.register(_drop_kept)  # a no-op but in a process that kept a worker


def kept_game(task: GameTask) -> GameRecord:
    """One game in this process' kept guarded worker (started by its first game,
    replaced when it died): what a Ray task plays, so that a Ray process pays a
    worker's start once, not every game."""
    if _KEPT and not _KEPT[0].proc.is_alive():
        _drop_kept()
    if not _KEPT:
        _KEPT.append(_Worker(_mp_context(), Path(tempfile.mkdtemp(prefix="pool-arena-kept-")), 0, 1))  # a CPU a task
    w = _KEPT[0]
    w.start(task)
    multiprocessing.connection.wait([w.conn, w.proc.sentinel])
    _, record, alive = _collect(w)
    if not alive:
        _drop_kept()
    return record


def _ray_game(task: GameTask) -> GameRecord:
    """One game on this Ray node (:func:`kept_game`), the node's id kept in ``meta.timing.node``."""
    import ray

    record = kept_game(task)
    record.meta.setdefault("timing", {})["node"] = ray.get_runtime_context().get_node_id()
    return record


def import_ray() -> Any:
    """Ray (an optional extra: imported only when its backend is asked for), set to run
    tasks in each node's own installation of the project: a driver started by ``uv run``
    must not make Ray replay that ``uv run`` on its workers (a copy of this folder in a
    new environment, without the extra)."""
    os.environ.setdefault("RAY_ENABLE_UV_RUN_RUNTIME_ENV", "0")
    try:
        import ray
    except ImportError as e:
        raise RuntimeError("the ray backend needs Ray: `uv sync --extra ray` or `pip install .[ray]`") from e
    return ray


def _run_ray(tasks: Iterator[GameTask], workers: int, address: str | None) -> Iterator[tuple[GameTask, dict]]:
    ray = import_ray()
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
    remote = ray.remote(num_cpus=1, max_retries=0, scheduling_strategy="SPREAD")(_ray_game)  # games on every node
    pending: dict[Any, GameTask] = {}
    try:
        while True:
            while len(pending) < 2 * workers and (t := next(tasks, None)) is not None:
                pending[remote.remote(t)] = t
            if not pending:
                return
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
