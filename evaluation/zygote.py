"""A pre-imported parent of hosted Python players: a new game costs a fork, not an import.

A fresh ``python -m evaluation.player_host`` imports pooltool, numba's compiled kernels
and the agents: seconds, once per player and game. Where players run in namespaces
(:meth:`evaluation.sandbox.Isolation.uses_namespaces`), a referee process starts one
zygote instead: a fresh interpreter (``python -m evaluation.zygote``, started by exec,
so it holds nothing of the referee) that imports all that once, before any player code
runs, and from then on only forks. For each seat of each game the referee sends it a
request and the player's ends of three new pipes and of a control socket over a socket
pair (``SCM_RIGHTS``); the zygote forks

- a keeper, which enters new user, PID, network and mount namespaces (as
  :data:`evaluation.sandbox.NAMESPACES` does) and forks
- PID 1 of the new namespaces (private ``/proc`` and ``/dev/shm``, the run's folder
  read-only: as :mod:`evaluation.sandbox`'s shell does), which forks
- the player host (:func:`evaluation.player_host.main`, on the pipes; with the memory
  cap; in a user namespace nested in the first, so that it cannot undo PID 1's
  mounts), and waits for it.

When the host ends, or the referee asks the keeper (``kill``, or closing the control
socket), PID 1 ends and with it every process of the namespaces; the keeper sends the
host's exit status and exits. Each of these processes dies with its parent
(``PR_SET_PDEATHSIG``), the zygote with the referee process that started it.

Every game's player is a new fork of the clean zygote (never a reused child), so what
a player changes in its process (modules, objects, files it opened) no later game
sees. The zygote, the keeper and PID 1 run no player code; a player cannot see them
(another PID namespace), holds none of their descriptors (the host keeps only its
three pipes), and no path in the file system leads to the zygote's socket.

Without namespaces, players start as programs of their own
(:meth:`~evaluation.sandbox.Isolation.spawn`): a zygote that players could see could be
signalled, and the next game's innocent player charged for it.
"""

from __future__ import annotations

import atexit
import contextlib
import json
import os
import select
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from evaluation.sandbox import die_with_parent

HOST = ["-m", "evaluation.player_host"]
"""How :func:`evaluation.runner.host_command` runs a player host (after the interpreter)."""
MAIN = "import sys; from evaluation.zygote_process import main; sys.exit(main(sys.argv[1:]))"
"""The zygote's program (:func:`evaluation.zygote_process.main`), given its socket's fd."""

KEEPER_UP = b"up"
"""A keeper's first message: the zygote forked it (what comes next is the exit status)."""
KEEPER_LOST = -signal.SIGKILL
"""The exit status of a player whose keeper ended without reporting one (its processes
died with it)."""


# -- the referee's side ---------------------------------------------------------------
def hosts(argv: list[str], uses_namespaces: bool) -> bool:
    """Whether the zygote starts the player ``argv``: a player host, in namespaces."""
    return uses_namespaces and argv[:1] == [sys.executable] and argv[1:3] == HOST


class ForkedPlayer:
    """The referee's handle on a player the zygote forked: what
    :class:`~evaluation.remote.RemotePlayer` and :func:`evaluation.sandbox.end` use of
    a ``Popen`` (its pipes, ``poll``, ``wait``, ``kill``, ``returncode``)."""

    def __init__(self, stdin: Any, stdout: Any, stderr: Any, ctrl: socket.socket):
        self.stdin, self.stdout, self.stderr, self._ctrl = stdin, stdout, stderr, ctrl
        self.returncode: int | None = None

    def poll(self) -> int | None:
        if self.returncode is None and select.select([self._ctrl], [], [], 0)[0]:
            self._read_status()
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        if self.returncode is None:
            if not select.select([self._ctrl], [], [], timeout)[0]:
                raise subprocess.TimeoutExpired("player host", timeout or 0.0)
            self._read_status()
        assert self.returncode is not None
        return self.returncode

    def kill(self) -> None:
        """Ask the keeper to end the player's namespaces (at once)."""
        if self.returncode is None:
            with contextlib.suppress(OSError):
                self._ctrl.send(b"kill")

    def _read_status(self) -> None:
        try:
            data = self._ctrl.recv(64)
            self.returncode = int(data) if data else KEEPER_LOST
        except (OSError, ValueError):
            self.returncode = KEEPER_LOST
        self._ctrl.close()


class Zygote:
    """The referee's handle on a zygote process (see the module docstring)."""

    def __init__(self, env: dict[str, str]):
        self._sock, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        with theirs:
            self.proc = subprocess.Popen([sys.executable, "-c", MAIN, str(theirs.fileno())],
                                         pass_fds=[theirs.fileno()], stdin=subprocess.DEVNULL, env=env,
                                         start_new_session=True, preexec_fn=die_with_parent)
        self.owner = os.getpid()

    def alive(self) -> bool:
        return self.owner == os.getpid() and self.proc.poll() is None

    def fork(self, args: list[str], protect: list[str], memory_mb: int | None, deadline: float) -> ForkedPlayer:
        """A new player host (``python -m evaluation.player_host ARGS``) in namespaces of
        its own, once its keeper runs. Raises ``ConnectionError`` if the zygote is gone
        (before it forked the keeper), ``TimeoutError`` if no keeper runs by ``deadline``
        (``time.monotonic()``)."""
        request = json.dumps({"args": args, "protect": [str(Path(p).resolve()) for p in protect],
                              "memory_kb": None if memory_mb is None else memory_mb * 1024}).encode()
        in_r, in_w = os.pipe()
        out_r, out_w = os.pipe()
        err_r, err_w = os.pipe()
        ctrl, keeper = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        try:
            socket.send_fds(self._sock, [request], [in_r, out_w, err_w, keeper.fileno()])
        except OSError:
            for fd in (in_w, out_r, err_r):
                os.close(fd)
            ctrl.close()
            raise
        finally:
            for fd in (in_r, out_w, err_w):
                os.close(fd)
            keeper.close()
        player = ForkedPlayer(os.fdopen(in_w, "wb", buffering=0), os.fdopen(out_r, "rb", buffering=0),
                              os.fdopen(err_r, "rb", buffering=0), ctrl)
        try:
            if not select.select([ctrl], [], [], max(0.0, deadline - time.monotonic()))[0]:
                raise TimeoutError("the zygote forked no player in time")
            if ctrl.recv(16) != KEEPER_UP:
                raise ConnectionError("the zygote ended before it forked the player")
        except BaseException:
            for f in (player.stdin, player.stdout, player.stderr, ctrl):
                f.close()
            raise
        return player

    def close(self) -> None:
        """End the zygote (it exits when its socket closes; its children die with it)."""
        self._sock.close()
        try:
            self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


_SHARED: Zygote | None = None


def spawn(argv: list[str], env: dict[str, str], protect: list[str], memory_mb: int | None,
          deadline: float) -> ForkedPlayer:
    """Fork the player host ``argv`` (see :func:`hosts`) from this process' zygote,
    starting the zygote (with ``env``) first if there is none or it died (also if it
    dies with the request: the player is not charged for that). Raises
    ``TimeoutError`` if no player runs by ``deadline`` (``time.monotonic()``)."""
    global _SHARED
    for attempt in (0, 1):
        if _SHARED is not None and not _SHARED.alive():
            _drop_shared()
        if _SHARED is None:
            _SHARED = Zygote(env)
        try:
            return _SHARED.fork(argv[3:], protect, memory_mb, deadline)
        except ConnectionError:  # it died since: once more with a new one
            if attempt:
                raise
            _drop_shared()
    raise AssertionError("unreachable")


def _drop_shared() -> None:
    global _SHARED
    if _SHARED is not None and _SHARED.owner == os.getpid():
        _SHARED.close()
    _SHARED = None


def pids() -> list[int]:
    """The pid of this process' zygote (none if it has none): a child to spare when a
    worker ends the orphans of a game (:func:`evaluation.sandbox.kill_children`)."""
    return [_SHARED.proc.pid] if _SHARED is not None and _SHARED.alive() else []


@atexit.register
def _close_shared() -> None:
    if _SHARED is not None and _SHARED.owner == os.getpid():
        _SHARED.close()
