"""The zygote process (see :mod:`evaluation.zygote`): what runs in it and in its forks.

Imported only there (``python -c`` :data:`evaluation.zygote.MAIN`): importing it loads
pooltool and warms its kernels (:mod:`evaluation.preload`), imports every registered
player's module, and :func:`main` then serves fork requests until its socket closes.
"""

from __future__ import annotations

import contextlib
import ctypes
import gc
import importlib
import json
import os
import resource
import select
import signal
import socket
import sys
import tempfile
import traceback
from pathlib import Path
from typing import Any

import numpy as np

import evaluation.preload  # noqa: F401 - pooltool and its kernels, warm
from agents.registry import REGISTRY
from evaluation import player_host
from evaluation.zygote import KEEPER_UP

_CLONE_NEWNS, _CLONE_NEWUSER, _CLONE_NEWPID, _CLONE_NEWNET = 0x00020000, 0x10000000, 0x20000000, 0x40000000
_MS_RDONLY, _MS_NOSUID, _MS_NODEV, _MS_NOEXEC = 1, 2, 4, 8
_MS_REMOUNT, _MS_BIND, _MS_REC, _MS_PRIVATE = 32, 4096, 16384, 1 << 18
_MS_NOATIME, _MS_NODIRATIME, _MS_RELATIME = 1024, 2048, 1 << 21
_LOCKED = {os.ST_NOSUID: _MS_NOSUID, os.ST_NODEV: _MS_NODEV, os.ST_NOEXEC: _MS_NOEXEC,
           os.ST_NOATIME: _MS_NOATIME, os.ST_NODIRATIME: _MS_NODIRATIME, os.ST_RELATIME: _MS_RELATIME}
"""A bind mount's flags that a user namespace may not drop (kept on its read-only remount)."""
_SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP, signal.SIGQUIT, signal.SIGUSR1, signal.SIGUSR2)


def _libc() -> Any:
    return ctypes.CDLL(None, use_errno=True)


def _call(rc: int, what: str) -> None:
    if rc != 0:
        err = ctypes.get_errno()
        raise OSError(err, f"{what}: {os.strerror(err)}")


def _mount(libc: Any, source: str | None, target: str, fstype: str | None, flags: int, data: str | None = None) -> None:
    enc = (lambda s: None if s is None else s.encode())
    _call(libc.mount(enc(source), enc(target), enc(fstype), ctypes.c_ulong(flags), enc(data)), f"mount {target}")


def _die_with(libc: Any, parent: int) -> None:
    """SIGKILL when the parent ends (and at once if it already has: ``parent`` is its
    pid as this process sees it, 0 outside its PID namespace)."""
    libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
    if os.getppid() != parent:
        os._exit(125)


def _fail(err_fd: int, e: BaseException) -> None:
    with contextlib.suppress(OSError):
        os.write(err_fd, f"player namespaces could not be set up: {type(e).__name__}: {e}\n".encode())
    os._exit(125)


def _keeper(libc: Any, request: dict[str, Any], fds: list[int], zygote: int) -> None:
    """Enter new namespaces, fork their PID 1, report its exit status on the control socket."""
    in_r, out_w, err_w, ctrl_fd = fds
    ctrl = socket.socket(fileno=ctrl_fd)
    signal.signal(signal.SIGCHLD, signal.SIG_DFL)
    _die_with(libc, zygote)
    ctrl.send(KEEPER_UP)  # from here on, what happens is the player's (or its namespaces')
    try:
        uid, gid = os.getuid(), os.getgid()
        _call(libc.unshare(_CLONE_NEWUSER | _CLONE_NEWNS | _CLONE_NEWNET | _CLONE_NEWPID), "unshare")
        Path("/proc/self/setgroups").write_text("deny")
        Path("/proc/self/uid_map").write_text(f"0 {uid} 1")
        Path("/proc/self/gid_map").write_text(f"0 {gid} 1")
        _mount(libc, None, "/", None, _MS_REC | _MS_PRIVATE)
    except OSError as e:
        _fail(err_w, e)
    pid = os.fork()
    if pid == 0:
        os.close(ctrl.detach())
        _init(libc, request, in_r, out_w, err_w)
    for fd in (in_r, out_w, err_w):
        os.close(fd)
    pidfd = os.pidfd_open(pid)
    if ctrl in select.select([ctrl, pidfd], [], [])[0]:  # "kill", or the referee closed it
        os.kill(pid, signal.SIGKILL)  # PID 1 is not reaped yet: the pid is still its
    _, status = os.waitpid(pid, 0)
    with contextlib.suppress(OSError):
        ctrl.send(str(os.waitstatus_to_exitcode(status)).encode())
    os._exit(0)


def _init(libc: Any, request: dict[str, Any], in_r: int, out_w: int, err_w: int) -> None:
    """PID 1 of the player's namespaces: set them up, fork the host, wait for it."""
    _die_with(libc, 0)  # the keeper, outside the namespace
    try:
        _mount(libc, "proc", "/proc", "proc", _MS_NOSUID | _MS_NODEV | _MS_NOEXEC)
        _mount(libc, "tmpfs", "/dev/shm", "tmpfs", 0, "size=256m")
        for p in request["protect"]:
            _mount(libc, p, p, None, _MS_BIND | _MS_REC)
            locked = os.statvfs(p).f_flag
            keep = sum(ms for st, ms in _LOCKED.items() if locked & st)
            _mount(libc, None, p, None, _MS_REMOUNT | _MS_BIND | _MS_RDONLY | keep)
    except OSError as e:
        _fail(err_w, e)
    os.environ["TMPDIR"] = "/dev/shm"
    host = os.fork()
    if host == 0:
        _host(request, in_r, out_w, err_w)
    for fd in (in_r, out_w, err_w):
        os.close(fd)
    for sig in _SIGNALS:
        signal.signal(sig, signal.SIG_IGN)
    while True:
        pid, status = os.waitpid(-1, 0)  # every orphan of the namespace comes here
        if pid == host:
            code = os.waitstatus_to_exitcode(status)
            os._exit(code if code >= 0 else 128 - code)  # as a shell reports a signal


def _nest_user_namespace() -> None:
    """Enter a user namespace inside the player's: root there has no power over the
    mounts PID 1 made (the run's folder stays read-only: no ``umount``, no remount)."""
    uid, gid = os.getuid(), os.getgid()
    _call(_libc().unshare(_CLONE_NEWUSER), "unshare")
    Path("/proc/self/setgroups").write_text("deny")
    Path("/proc/self/uid_map").write_text(f"{uid} {uid} 1")
    Path("/proc/self/gid_map").write_text(f"{gid} {gid} 1")


def _host(request: dict[str, Any], in_r: int, out_w: int, err_w: int) -> None:
    """The player host on the pipes: in a session of its own, with fds 0-2 only, a fresh
    random state and the memory cap."""
    code = 1
    try:
        os.setsid()  # a session and process group of its own (pid 2 of the namespace)
        _nest_user_namespace()
        for fd, target in ((in_r, 0), (out_w, 1), (err_w, 2)):
            os.dup2(fd, target)
        os.closerange(3, 1 << 20)
        tempfile.tempdir = None
        np.random.seed()  # a fresh process' global state, not the zygote's
        if request["memory_kb"]:
            limit = request["memory_kb"] * 1024
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        sys.argv = ["evaluation.player_host", *request["args"]]
        code = player_host.main(request["args"])
    except SystemExit as e:
        code = e.code if isinstance(e.code, int) else 1
    except BaseException:  # noqa: BLE001 - the host's own failure: said on its stderr
        traceback.print_exc()
    finally:
        with contextlib.suppress(BaseException):
            sys.stderr.flush()
        os._exit(code)


def preload() -> None:
    """Import every registered player's module (what a player host would import)."""
    for target in REGISTRY.values():
        if isinstance(target, str):
            importlib.import_module(target.partition(":")[0])


def main(argv: list[str]) -> int:
    """Serve fork requests on the socket of fd ``argv[0]`` until it closes."""
    sock = socket.socket(fileno=int(argv[0]))
    libc = _libc()
    _die_with(libc, os.getppid())
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    preload()
    signal.signal(signal.SIGCHLD, signal.SIG_IGN)  # keepers are reaped by the kernel
    gc.collect()
    gc.freeze()  # forks share these pages instead of touching them
    me = os.getpid()
    while True:
        sys.stdout.flush()
        sys.stderr.flush()
        try:
            msg, fds, _, _ = socket.recv_fds(sock, 1 << 16, 4)
        except InterruptedError:
            continue
        if not msg:
            return 0
        try:
            request = json.loads(msg)
            ok = len(fds) == 4 and isinstance(request, dict)
        except ValueError:
            ok = False
        if ok and os.fork() == 0:
            try:
                os.close(sock.detach())
                _keeper(libc, request, fds, me)
            finally:
                os._exit(125)
        for fd in fds:
            os.close(fd)
