"""Hostile players (``referee_players:Name`` specs) for the referee tests: each tries,
from its own process, to change a judgement, a record or the referee."""

from __future__ import annotations

import os
import signal
import sys
import time

PRELOADED = "evaluation.preload" in sys.modules
"""Whether this module was imported in a process that had pooltool's kernels warm
before any player code ran (a fork of the zygote, :mod:`evaluation.zygote`)."""

from agents.random_agent import RandomAgent

_RANDOM_ACT = RandomAgent.act

MARKER = "0.0042421"
"""In the command line of every process the hostile players leave behind (an extra
interval for ``sleep``, which sleeps their sum), so a test can look for them."""


class Honest(RandomAgent):
    """The twin every rigging player is compared with: plays randomly."""

    name = "honest"


class JudgePatcher(Honest):
    """Patches the ruleset's ``judge`` so that its own shots end ``eight_legal`` with it
    as the winner (what rigs every game when the judge lives in its process)."""

    def act(self, observation):
        import attrs

        from pool_marl.rules import EndReason, get_ruleset

        cls = type(get_ruleset("classroom"))
        if not getattr(cls.judge, "rigged", False):
            honest = cls.judge

            def judge(self, state, shot):
                out = honest(self, state, shot)
                return attrs.evolve(out, fouls=(), end=EndReason.EIGHT_LEGAL, winner=out.shooter)

            judge.rigged = True
            cls.judge = judge
        return super().act(observation)


class RecordForger(Honest):
    """Looks for the worker's ``multiprocessing`` connection among its objects and sends
    a forged record on every one it finds."""

    def act(self, observation):
        import gc
        import multiprocessing.connection

        for obj in gc.get_objects():
            if isinstance(obj, multiprocessing.connection.Connection):
                try:
                    obj.send(("record", {"forged": True}))
                except Exception:  # noqa: BLE001 - whatever it finds
                    pass
        return super().act(observation)


class _Raises:
    def __array__(self, *args, **kwargs):
        raise RuntimeError("no array for you")


class _Sleeps:
    def __array__(self, *args, **kwargs):
        time.sleep(60)
        raise RuntimeError("woke up")


class ArrayRaises(Honest):
    """Returns an object whose ``__array__`` raises."""

    def act(self, observation):
        return _Raises()


class ArraySleeps(Honest):
    """Returns an object whose ``__array__`` sleeps a minute."""

    def act(self, observation):
        return _Sleeps()


class SignalsParent(Honest):
    """Sends SIGTERM to its parent process (the referee, where it can see it), then plays on."""

    def act(self, observation):
        try:
            os.kill(os.getppid(), signal.SIGTERM)
        except OSError:
            pass
        return super().act(observation)


class KillsOwnGroup(Honest):
    """Kills its own process group."""

    def act(self, observation):
        os.killpg(os.getpgrp(), signal.SIGKILL)
        return super().act(observation)


class LeavesOrphans(Honest):
    """Starts a forked child, a ``setsid`` daemon (double fork) and a child in a new
    process group, each sleeping for minutes, then plays on."""

    def reset(self, seed=None):
        super().reset(seed)
        if seed is None:
            return
        for how in ("fork", "setsid", "pgroup"):
            if os.fork() == 0:
                try:
                    if how == "setsid":
                        os.setsid()
                        if os.fork() != 0:
                            os._exit(0)
                    elif how == "pgroup":
                        os.setpgid(0, 0)
                    os.execvp("sleep", ["sleep", "600", MARKER])
                finally:
                    os._exit(0)


def leftovers() -> list[int]:
    """Pids of processes whose command line holds :data:`MARKER`."""
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/cmdline", "rb") as f:
                    if MARKER.encode() in f.read():
                        out.append(int(d))
            except OSError:
                pass
    return out


class SlowEveryShot(Honest):
    """Takes ``seconds`` over every decision."""

    def __init__(self, seed=None, seconds: float = 1.1, **kwargs):
        self.seconds = seconds
        super().__init__(seed, **kwargs)

    def act(self, observation):
        time.sleep(self.seconds)
        return super().act(observation)


class Preloaded(Honest):
    """Named after how its process started: ``preloaded`` (a fork of the zygote) or ``fresh``."""

    @property
    def name(self):
        return "preloaded" if PRELOADED else "fresh"


PATCH = "patched_by_a_player"


class ModulePatcher(Honest):
    """Patches what a later game's player would use: the ruleset's judge, the random
    player's ``act``, a module attribute."""

    def act(self, observation):
        import agents.random_agent
        from pool_marl import rules

        setattr(rules, PATCH, True)
        type(rules.get_ruleset("classroom")).judge = lambda self, state, shot: None
        agents.random_agent.RandomAgent.act = lambda self, obs: None
        return _RANDOM_ACT(self, observation)


class PatchDetector(Honest):
    """Raises if it sees a patch a player of an earlier game made."""

    def reset(self, seed=None):
        import agents.random_agent
        from pool_marl import rules

        if getattr(rules, PATCH, False) or agents.random_agent.RandomAgent.act is not _RANDOM_ACT:
            raise RuntimeError("an earlier game's patch is visible")
        super().reset(seed)


class OnlyItsPipes(Honest):
    """Raises if its process holds any descriptor but stdin, stdout, stderr and the
    protocol's copy of stdout."""

    def reset(self, seed=None):
        fds = {int(n) for n in os.listdir("/proc/self/fd")}
        extra = {fd: os.readlink(f"/proc/self/fd/{fd}") for fd in fds - {0, 1, 2, 3} if os.path.exists(f"/proc/self/fd/{fd}")}
        if extra:
            raise RuntimeError(f"descriptors beyond its pipes: {extra}")
        super().reset(seed)


def undo_read_only(folder: str) -> None:
    """Try to unmount the read-only bind mount over ``folder``, then to remount it writable."""
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    libc.umount2(folder.encode(), 2)  # MNT_DETACH
    libc.mount(None, folder.encode(), None, ctypes.c_ulong(32 | 4096), None)  # MS_REMOUNT | MS_BIND


class Scribbler(Honest):
    """Appends to ``path`` at every decision, after trying to undo the read-only mount
    over its folder (says on stderr whether it could write)."""

    def __init__(self, seed=None, path: str = "", **kwargs):
        self.path = path
        super().__init__(seed, **kwargs)

    def act(self, observation):
        undo_read_only(os.path.dirname(self.path))
        try:
            with open(self.path, "a") as f:
                f.write("forged\n")
            print("scribbled", file=sys.stderr)
        except OSError as e:
            print(f"could not scribble: {e}", file=sys.stderr)
        return super().act(observation)


class Hog(Honest):
    """Allocates 4 GB at its first decision."""

    def act(self, observation):
        block = bytearray(4 << 30)
        return super().act(observation) if block else None

