"""Progress of a long run: a live bar on a terminal, a few plain lines otherwise."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """Games done / total, a status text (e.g. the running win rate) and the ETA.

    On a TTY this is a ``rich`` live bar; otherwise one line every tenth of the run
    (so logs stay short). ``enabled=False`` prints nothing.
    """

    def __init__(self, total: int, done: int = 0, *, title: str = "games", enabled: bool = True,
                 stream: TextIO | None = None):
        self.total, self.done, self.title = total, done, title
        self.enabled = enabled
        self.stream = stream or sys.stderr
        self._rich = None
        self._t0 = time.monotonic()
        self._start_done = done
        self._next_line = done

    def __enter__(self) -> Progress:
        if self.enabled and self.stream.isatty():
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeElapsedColumn, TimeRemainingColumn
            from rich.progress import Progress as RichProgress

            self._rich = RichProgress(
                TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                TextColumn("{task.fields[status]}"), TimeElapsedColumn(), TextColumn("ETA"),
                TimeRemainingColumn(), console=Console(file=self.stream), transient=False,
            )
            self._rich.start()
            self._task = self._rich.add_task(self.title, total=self.total, completed=self.done, status="")
        return self

    def advance(self, status: str = "") -> None:
        self.done += 1
        if self._rich is not None:
            self._rich.update(self._task, advance=1, status=status)
        elif self.enabled and (self.done >= self._next_line or self.done == self.total):
            self._next_line = self.done + max(1, self.total // 10)
            print(f"{self.title}: {self.done}/{self.total} {status} [{self._eta()}]", file=self.stream, flush=True)

    def _eta(self) -> str:
        new = self.done - self._start_done
        elapsed = time.monotonic() - self._t0
        if new <= 0:
            return f"{elapsed:.0f} s"
        left = elapsed / new * (self.total - self.done)
        return f"{elapsed:.0f} s elapsed, ETA {left:.0f} s"

    def __exit__(self, *exc: object) -> None:
        if self._rich is not None:
            self._rich.stop()
