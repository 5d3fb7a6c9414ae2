"""The time limit of a player's decision: an alarm for Python code, a watchdog for the rest.

Every decision (``reset`` and each ``act``) runs inside :func:`decision`:

- **Alarm** (main thread only): ``SIGALRM`` raises :class:`DecisionTimeout` inside the
  player once the limit has passed; the game records the real elapsed time. Code stuck
  in native code sees the alarm only when it returns to Python.
- **Watchdog** (in a guarded worker, see :func:`guard_worker`): before each decision
  the worker writes which seat and shot are deciding, and since when, on its
  :class:`Board` (shared memory the parent reads); a native timer (``faulthandler``)
  writes the stuck thread's traceback and ends the worker if the decision has not
  returned ``grace`` seconds after the limit. The parent then sees the worker gone,
  reads the board and records that game as a forfeit of the deciding seat, with the
  elapsed time and where it was stuck. The same holds when a player ends the worker
  itself (``os._exit``, a crash in native code, a kill).

Games run in guarded workers on every backend that ``pool-arena`` uses (one worker for
``--workers 1``); only the in-process ``serial`` backend has the alarm alone.
"""

from __future__ import annotations

import contextlib
import faulthandler
import signal
import threading
import time
from collections.abc import Iterator
from typing import Any, TextIO

import attrs

STALL_GRACE = 5.0
"""Seconds past the decision limit after which a worker stuck in native code is ended."""


class DecisionTimeout(BaseException):
    """Raised inside a player's ``reset``/``act`` when it runs past its time limit.

    A ``BaseException`` so that a player's own ``except Exception`` cannot swallow it.
    """


@attrs.define
class Board:
    """A worker's decision board: shared memory the parent reads when the worker dies.

    ``cells`` holds ``[deciding (0/1), seat, shot, limit (0: none), start]`` with
    ``start`` on ``time.monotonic()`` (one clock for all processes of the machine).
    """

    cells: Any  # a multiprocessing.Array("d", 5, lock=False)

    def begin(self, seat: int, shot: int, limit: float | None) -> None:
        c = self.cells
        c[1], c[2], c[3], c[4] = seat, shot, limit or 0.0, time.monotonic()
        c[0] = 1.0

    def end(self) -> None:
        self.cells[0] = 0.0

    def read(self) -> dict[str, Any]:
        """``{"deciding", "seat", "shot", "limit", "elapsed"}`` as it stands."""
        c = list(self.cells)
        return {"deciding": c[0] == 1.0, "seat": int(c[1]), "shot": int(c[2]),
                "limit": c[3] or None, "elapsed": time.monotonic() - c[4]}


@attrs.define
class _Guard:
    board: Board
    grace: float
    stall_file: TextIO


_guard: _Guard | None = None
_now: tuple[int, int, float | None] | None = None  # (seat, shot, monotonic expiry) of the running decision


def current() -> tuple[int, int, float | None] | None:
    """``(seat, shot, seconds left or None)`` of the decision running now, or None
    (what a referee-side proxy of a player bounds its own waiting by)."""
    if _now is None:
        return None
    seat, shot, expires = _now
    return seat, shot, None if expires is None else expires - time.monotonic()


def player_may_interrupt() -> bool:
    """Whether a ``KeyboardInterrupt`` here can only come from a player.

    True in a guarded worker, or wherever SIGINT is ignored (a terminal's Ctrl-C is the
    parent's to handle), so the player that raised it forfeits; False in a process that
    takes Ctrl-C, where the interrupt is the user's and ends the run.
    """
    return _guard is not None or signal.getsignal(signal.SIGINT) is signal.SIG_IGN


def guard_worker(board: Board, stall_file: TextIO, grace: float = STALL_GRACE) -> None:
    """Make this process a guarded worker: decisions are marked on ``board`` and a
    decision still running ``grace`` s after its limit ends the process, after writing
    the stuck thread's traceback to ``stall_file``. SIGINT is ignored from now on."""
    global _guard
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _guard = _Guard(board, float(grace), stall_file)


@contextlib.contextmanager
def decision(seat: int, shot: int, seconds: float | None) -> Iterator[None]:
    """Bound one decision of ``seat`` (0/1) at ``shot`` to ``seconds`` (None: no limit).

    Raises :class:`DecisionTimeout` inside the block when the alarm fires. Outside the
    main thread there is no alarm: the caller compares the elapsed time afterwards.
    """
    global _now
    guard = _guard
    _now = (seat, shot, time.monotonic() + seconds if seconds else None)
    alarm = bool(seconds) and threading.current_thread() is threading.main_thread()
    if guard is not None:
        guard.board.begin(seat, shot, seconds)
        if seconds:
            faulthandler.dump_traceback_later(seconds + guard.grace, exit=True, file=guard.stall_file)
    if alarm:
        def _alarm(signum: int, frame: Any) -> None:
            raise DecisionTimeout(f"over the {seconds:g} s limit")

        previous = signal.signal(signal.SIGALRM, _alarm)
        signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        _now = None
        if alarm:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, previous)
        if guard is not None:
            if seconds:
                faulthandler.cancel_dump_traceback_later()
            guard.board.end()
