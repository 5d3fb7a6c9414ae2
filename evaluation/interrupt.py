"""Ctrl-C during a run: the first SIGINT stops it, later ones cannot disturb the clean-up.

A terminal's Ctrl-C reaches every process of the foreground group; wrappers such as
``uv run`` may forward another copy a moment later, and impatient users press twice.
Inside :func:`first_only` the first SIGINT raises ``KeyboardInterrupt`` as usual; every
later one is ignored until the outermost block ends, so stopping the workers, closing
the records and printing the message always finish. Worker processes ignore SIGINT
altogether (:func:`evaluation.deadline.guard_worker`).
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

_seen = False


def _handler(signum: int, frame: Any) -> None:
    global _seen
    if _seen:
        return
    _seen = True
    raise KeyboardInterrupt


@contextlib.contextmanager
def first_only(exiting: bool = False) -> Iterator[None]:
    """Within the block, only the first SIGINT interrupts (see the module docstring).

    Nested blocks share the outermost one's state. Outside the main thread, or where
    SIGINT is ignored (a worker, ``nohup``), it does nothing. ``exiting``: the process
    ends after the block, so once interrupted SIGINT stays ignored (a late copy of the
    signal cannot print a traceback on the way out).
    """
    global _seen
    previous = signal.getsignal(signal.SIGINT) if threading.current_thread() is threading.main_thread() else None
    if previous is None or previous is signal.SIG_IGN or previous is _handler:
        yield
        return
    _seen = False
    signal.signal(signal.SIGINT, _handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN if exiting and _seen else previous)


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """Hold SIGINT back while the block runs (e.g. writing a record and counting it), so
    an interrupt lands before or after it, never between its steps."""
    if not hasattr(signal, "pthread_sigmask") or threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


class Interrupted(KeyboardInterrupt):
    """A run stopped by Ctrl-C; what it kept.

    Attributes:
        kept: finished games in the records (all of them, earlier runs' included).
        out: the run's folder, or None.
    """

    def __init__(self, kept: int, out: Path | None):
        super().__init__(f"interrupted: {kept} finished games kept")
        self.kept, self.out = kept, out
