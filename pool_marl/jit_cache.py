"""Whether numba's on-disk cache of the physics is cold, and a one-line notice if it is.

pooltool and :mod:`pool_marl.engine` compile their kernels with numba
(``cache=True``) on the first simulation in an environment: about half a minute of CPU,
then loaded from the cache in a fraction of a second. A first run that goes quiet that long looks
hung, so :func:`notice_once` says, once per process and only when the cache is cold,
what is happening.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable
from types import ModuleType
from typing import Any

NOTICE = ("pool_marl: first simulation in this environment: compiling the physics with numba "
          "(about half a minute of CPU, once; later runs load it from the cache)")

_noticed = False


def _cached_dispatchers(module: ModuleType, own: bool = False, entry_points: bool = False) -> list[Any]:
    """The index files of the module's numba functions compiled with ``cache=True``
    (``own``: only those defined in the module, not imported into it; ``entry_points``:
    not those compiled into their callers)."""
    out = []
    for value in vars(module).values():
        if own and getattr(getattr(value, "py_func", None), "__module__", None) != module.__name__:
            continue
        if entry_points and getattr(value, "targetoptions", {}).get("inline") == "always":
            continue
        cache = getattr(value, "_cache", None)
        index = getattr(getattr(cache, "_cache_file", None), "_index_path", None)
        if index is not None:
            out.append(index)
    return out


def cache_is_cold(modules: Iterable[ModuleType] | None = None) -> bool:
    """True when a simulation would compile: one of the compiled loop's entry points
    (the kernels of :mod:`pool_marl.engine.loop` compiled as functions of their own, which
    hold every other kernel they call; the ones compiled into their callers are left
    out, see :func:`pool_marl.engine.jit.kernel`) has no cache index file, or none of
    pooltool's loaded kernels has one (a fresh environment). (Not every pooltool kernel
    is used by a shot, so only "none of them" counts.)"""
    if modules is None:
        from pool_marl.engine import loop

        pooltool = [m for name, m in list(sys.modules.items()) if name.startswith("pooltool") and m is not None]
        own = _cached_dispatchers(loop, own=True, entry_points=True)
        return not own or not all(os.path.exists(p) for p in own) or not any(
            os.path.exists(p) for m in pooltool for p in _cached_dispatchers(m))
    return not all(os.path.exists(p) for m in modules for p in _cached_dispatchers(m))


def notice_once(stream: Any = None) -> None:
    """Print :data:`NOTICE` to stderr if the cache is cold; checks once per process."""
    global _noticed
    if _noticed:
        return
    _noticed = True
    if cache_is_cold():
        print(NOTICE, file=stream or sys.stderr, flush=True)
