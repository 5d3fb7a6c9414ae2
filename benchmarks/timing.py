"""Helpers of the benchmarks in this folder: time every call of a function, write a result."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any


def timed(fn: Callable[..., Any], times: list[float]) -> Callable[..., Any]:
    """``fn`` that appends each call's wall time (s) to ``times``."""

    def wrapper(*a: Any, **kw: Any) -> Any:
        t0 = time.perf_counter()
        try:
            return fn(*a, **kw)
        finally:
            times.append(time.perf_counter() - t0)

    return wrapper


def report(lines: list[str], out: str | None) -> int:
    """Print a Markdown result and write it to ``out`` (if given); the exit code 0."""
    text = "\n".join(lines) + "\n"
    print(text)
    if out:
        with open(out, "w") as f:
            f.write(text)
    return 0
