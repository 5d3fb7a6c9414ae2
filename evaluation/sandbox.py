"""Player processes: how they are started, confined and ended.

Every player process starts in a session of its own (so a signal to its process group
stays there). Where unprivileged user namespaces exist (Linux, ``unshare`` from
util-linux), it also runs in new user, PID, network and mount namespaces
(:data:`NAMESPACES`): it sees only its own processes (it cannot signal the referee,
the ``pool-arena`` process or the opponent), it has no network (only a loopback that
is down), the run's folder (records, logs) is read-only to it, and its ``/dev/shm``
(``$TMPDIR``) is its own. The rest of the file system is as writable to it as to the
user who runs ``pool-arena`` (numba writes its compiled-code cache next to the
sources); run untrusted players from a read-only install to protect the sources. Its
first process in there is a small shell (PID 1 of the namespace); killing that shell
ends every process of the namespace, so nothing a player starts outlives its game, and
every player process dies with the worker that started it (``PR_SET_PDEATHSIG``).
A hosted Python player is not started as a program there but forked, in namespaces of
the same kind, from its worker's pre-imported zygote (:mod:`evaluation.zygote`): a new
game costs a fork, not an import of pooltool.

Where namespaces are missing (:func:`namespaces_error` says why), the player is only in
its own session: at the end of the game its process group is killed, and a guarded
worker (a child subreaper, :func:`become_subreaper`) kills every orphan a player left
behind after each game (:func:`kill_children`). There a player can still signal any
process of the same user; ``docs/protocol.md`` says what that allows.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import attrs

MODES = ("auto", "namespaces", "process", "none")
"""``--isolation``: ``auto`` (namespaces where available, else ``process``),
``namespaces`` (refuse to run without them), ``process`` (own process and session
only), ``none`` (Python players in the referee's process: a trust choice)."""

STARTUP_TIMEOUT = 60.0
"""Seconds a player process has to start and answer ``hello`` (Python players import
pooltool: seconds on a loaded machine); not counted on its game clock."""

_INIT = r"""
mount -t tmpfs -o size=256m tmpfs /dev/shm || exit 125
IFS='
'
for p in $POOL_ARENA_PROTECT; do mount --bind "$p" "$p" && mount -o remount,bind,ro "$p" || exit 125; done
unset IFS POOL_ARENA_PROTECT
if [ -n "$POOL_ARENA_MEMORY_KB" ]; then ulimit -v "$POOL_ARENA_MEMORY_KB" || exit 125; fi
unset POOL_ARENA_MEMORY_KB
export TMPDIR=/dev/shm
exec 3<&0
unshare --user --map-current-user "$@" <&3 3<&- &
wait $!
"""
"""PID 1 of a player's namespaces: give it a private ``/dev/shm``, make the folders in
``$POOL_ARENA_PROTECT`` (one a line: the run's records) read-only, apply the memory
cap, run the player (stdin passed on explicitly: a background job's is /dev/null; in a
user namespace nested in the first, so that it cannot undo these mounts) and wait for
it."""

_PLAIN = r"""
if [ -n "$POOL_ARENA_MEMORY_KB" ]; then ulimit -v "$POOL_ARENA_MEMORY_KB" || exit 125; fi
unset POOL_ARENA_MEMORY_KB
exec "$@"
"""

NAMESPACES = ["unshare", "--user", "--map-root-user", "--pid", "--fork", "--kill-child", "--net", "--mount",
              "--propagation", "private", "--mount-proc"]


@functools.cache
def namespaces_error() -> str | None:
    """Why players cannot run in namespaces here (None: they can)."""
    if not sys.platform.startswith("linux"):
        return f"no Linux namespaces on {sys.platform}"
    if shutil.which("unshare") is None or shutil.which("sh") is None:
        return "no `unshare` command (util-linux)"
    try:
        p = subprocess.run([*NAMESPACES, "sh", "-c", _INIT, "sh", "true"], capture_output=True, timeout=30,
                           stdin=subprocess.DEVNULL)
    except (OSError, subprocess.TimeoutExpired) as e:
        return f"unshare failed ({e})"
    if p.returncode != 0:
        err = p.stderr.decode(errors="replace").strip().splitlines()
        return f"unprivileged user namespaces are not available ({err[-1] if err else f'exit code {p.returncode}'})"
    return None


def _mode(value: str) -> str:
    if value not in MODES:
        raise ValueError(f"isolation: one of {MODES}, got {value!r}")
    return value


def _memory(value: int | None) -> int | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"player_memory: expected a whole number of MB >= 1, got {value!r}")
    return value


@attrs.frozen
class Isolation:
    """How the players of a game run (see the module docstring).

    Attributes:
        mode: one of :data:`MODES`.
        memory_mb: the address-space cap of each player process (MB), or None.
        startup_timeout: seconds to start and answer ``hello``.
    """

    mode: str = attrs.field(default="auto", converter=_mode)
    memory_mb: int | None = attrs.field(default=None, converter=_memory)
    startup_timeout: float = STARTUP_TIMEOUT

    @property
    def isolated(self) -> bool:
        """Whether Python players run in processes of their own."""
        return self.mode != "none"

    def check(self) -> None:
        """Raise ``ValueError`` (one line) if ``namespaces`` are asked for and missing."""
        if self.mode == "namespaces" and (why := namespaces_error()) is not None:
            raise ValueError(f"isolation: namespaces asked for, but {why}; use --isolation process")

    def uses_namespaces(self) -> bool:
        if self.mode == "process":
            return False
        return namespaces_error() is None  # auto, namespaces (checked), none (for exec: players)

    def command(self, argv: list[str]) -> list[str]:
        """``argv`` wrapped for this isolation."""
        if self.uses_namespaces():
            return [*NAMESPACES, "sh", "-c", _INIT, "sh", *argv]
        return ["sh", "-c", _PLAIN, "sh", *argv] if self.memory_mb else list(argv)

    def spawn(self, argv: list[str], env: dict[str, str] | None = None,
              protect: list[str] | None = None) -> subprocess.Popen:
        """The player process, in a session of its own, with pipes for stdin, stdout
        and stderr (and no other descriptor of ours); in namespaces, the folders
        ``protect`` are read-only to it."""
        env = dict(os.environ if env is None else env)
        env["POOL_ARENA_PROTECT"] = "\n".join(str(Path(p).resolve()) for p in protect or [])
        if self.memory_mb:
            env["POOL_ARENA_MEMORY_KB"] = str(self.memory_mb * 1024)
        return subprocess.Popen(self.command(argv), stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, start_new_session=True, close_fds=True, env=env,
                                bufsize=0, preexec_fn=die_with_parent if _LIBC is not None else None)


def _load_libc() -> Any:
    if not sys.platform.startswith("linux"):
        return None
    try:
        return ctypes.CDLL(None, use_errno=True)
    except OSError:
        return None


_LIBC = _load_libc()


def die_with_parent() -> None:
    """In the new process, before it runs the player: SIGKILL when the process that
    started it (the referee's worker) ends, however it ends (and with it, in
    namespaces, the namespace)."""
    _LIBC.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG


def end(proc: Any, grace: float = 0.0) -> None:
    """End a player process and everything it started (see the module docstring):
    after ``grace`` seconds for it to exit by itself, kill its process group (and with
    it, in namespaces, the namespace), then reap it. ``proc``: a ``Popen`` or a
    :class:`evaluation.zygote.ForkedPlayer` (whose keeper ends its namespaces)."""
    deadline = time.monotonic() + grace
    while grace > 0 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.002)
    if isinstance(proc, subprocess.Popen):
        for pid in _children(proc.pid):  # the namespace's PID 1: its death ends the namespace
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)
        with contextlib.suppress(OSError):
            os.killpg(proc.pid, signal.SIGKILL)
    with contextlib.suppress(OSError):
        proc.kill()
    proc.wait()
    for f in (proc.stdin, proc.stdout, proc.stderr):
        with contextlib.suppress(OSError):
            if f is not None:
                f.close()


def _children(pid: int) -> list[int]:
    out: list[int] = []
    with contextlib.suppress(OSError):
        for task in Path(f"/proc/{pid}/task").iterdir():
            with contextlib.suppress(OSError):
                out += [int(c) for c in (task / "children").read_text().split()]
    return out


def become_subreaper() -> bool:
    """Make this process the child subreaper of its descendants (Linux): orphans of a
    player come back to it instead of to init, so :func:`kill_children` finds them."""
    return _LIBC is not None and _LIBC.prctl(36, 1, 0, 0, 0) == 0  # PR_SET_CHILD_SUBREAPER


def kill_children(spare: Iterable[int] = ()) -> int:
    """Kill and reap every child of this process but ``spare`` (a guarded worker's
    children are all players' processes, or their orphans, and its zygote); how many
    there were."""
    killed, spare = 0, set(spare)
    for _ in range(100):  # a dying orphan's own orphans come back to us in turn
        pids = [p for p in _children(os.getpid()) if p not in spare]
        if not pids:
            break
        for pid in pids:
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)
            with contextlib.suppress(ChildProcessError, OSError):
                os.waitpid(pid, 0)
            killed += 1
    return killed


def describe_exit(returncode: int | None) -> str:
    if returncode is None:
        return "still running"
    if returncode < 0:
        with contextlib.suppress(ValueError):
            return f"killed by {signal.Signals(-returncode).name}"
        return f"killed by signal {-returncode}"
    if returncode > 128 and returncode - 128 in {s.value for s in signal.Signals}:
        return f"killed by {signal.Signals(returncode - 128).name}"  # as the namespace's shell reports it
    return f"exit code {returncode}"


def player_env(extra_path: list[str] | None = None) -> dict[str, str]:
    """The environment of a player process: ours, with ``PYTHONPATH`` holding this
    process' ``sys.path`` (so ``module:Class`` players import as they would here)."""
    env = dict(os.environ)
    paths = [p for p in (extra_path or sys.path) if p]
    env["PYTHONPATH"] = os.pathsep.join(paths)
    return env
