"""Test players (``arena_helpers:Name`` specs) and small layouts for the evaluation tests."""

from __future__ import annotations

import re
import time

import numpy as np

from agents.random_agent import RandomAgent
from evaluation import GameSettings, Runner
from pool_marl.records import GameRecord
from pool_marl.config import GameConfig


class _Counting(RandomAgent):
    """A random player that counts its decisions in the game."""

    def reset(self, seed=None):
        super().reset(seed)
        self.decisions = 0


class SaysItsThreads:
    """Raises at its first decision, naming the threads its process's batch calls use."""

    name = "says-threads"

    def act(self, observation):
        from pool_marl.batch import default_threads

        raise RuntimeError(f"threads={default_threads()}")


class Crasher(_Counting):
    """Plays randomly, then raises on its ``crash_at``-th decision (0-based)."""

    name = "crasher"

    def __init__(self, seed=None, crash_at: int = 1):
        self.crash_at = crash_at
        super().__init__(seed)

    def act(self, observation):
        self.decisions += 1
        if self.decisions > self.crash_at:
            raise RuntimeError("boom: the policy crashed")
        return super().act(observation)


class Sleeper(_Counting):
    """Plays randomly but stalls ``seconds`` on its second decision; swallows every
    ``Exception`` around the stall (it must still lose on time)."""

    name = "sleeper"

    def __init__(self, seed=None, seconds: float = 30.0):
        self.seconds = seconds
        super().__init__(seed)

    def act(self, observation):
        self.decisions += 1
        if self.decisions == 2:
            try:
                time.sleep(self.seconds)
            except Exception:  # noqa: BLE001 - the point of the test
                pass
        return super().act(observation)


class NaNPlayer(RandomAgent):
    """Returns a NaN cue speed: the environment refuses it."""

    name = "nan"

    def act(self, observation):
        a = super().act(observation)
        a[0] = np.nan
        return a


class OnlyAct:
    """The least a player may be: ``act`` alone (no ``reset``, no ``name``, no base class)."""

    def act(self, observation):
        return np.array([2.0, 90.0, 0.0, 0.0, 0.0])


SMALL = {"cue": (0.5, 0.5), "1": (0.5, 1.2), "2": (0.2, 0.9), "9": (0.3, 1.5), "10": (0.8, 0.3), "8": (0.7, 1.6)}
"""Two solids, two stripes and the 8: a random-vs-random game takes well under a second."""

TINY = {"cue": (0.5, 0.5), "1": (0.5, 1.2), "9": (0.3, 1.5), "8": (0.7, 1.6)}
"""One ball each and the 8: the cheapest real game."""

SMALL_SETTINGS = GameSettings(GameConfig(layout=SMALL))
SERIAL = Runner(backend="serial")
"""In this process: for tests of what the games give, not of how they are guarded."""


def strip_times(records):
    """Records (as their JSON form) without the (machine-dependent) timings, in game order."""
    out = []
    for r in sorted((r.to_dict() for r in records), key=lambda r: r["meta"]["game"]):
        assert r["meta"]["timing"]["wall_s"] >= 0 and all(s["decision_time"] >= 0 for s in r["shots"])
        r = dict(r, shots=[{k: v for k, v in s.items() if k != "decision_time"} for s in r["shots"]],
                 meta={k: v for k, v in r["meta"].items() if k != "timing"})
        if r.get("forfeit"):  # a timeout's reason states the time it really took
            reason = re.sub(r"(took|after) (≥)?[0-9.]+ s", r"\1 <t> s", r["forfeit"]["reason"])
            r["forfeit"] = dict(r["forfeit"], reason=reason)
        out.append(r)
    return out


class NativeStaller(_Counting):
    """Stalls in native code (a long key derivation) on its second decision: the alarm
    cannot interrupt it; only the worker's watchdog can."""

    name = "native_staller"

    def act(self, observation):
        self.decisions += 1
        if self.decisions == 2:
            import hashlib

            hashlib.pbkdf2_hmac("sha256", b"p", b"s", 200_000_000)
        return super().act(observation)


GATE = "POOL_ARENA_TEST_GATE"


class Gated(RandomAgent):
    """Plays randomly; while the file named by ``$POOL_ARENA_TEST_GATE`` exists, blocks
    in ``act`` unless its reset seed is listed in that file. A test lets chosen games
    finish and holds the others, so it can act on a state instead of on timing."""

    name = "gated"

    def reset(self, seed=None):
        super().reset(seed)
        self.seed = seed

    def act(self, observation):
        import os
        from pathlib import Path

        gate = os.environ.get(GATE)
        while gate and Path(gate).exists() and str(self.seed) not in Path(gate).read_text().split():
            time.sleep(0.02)
        return super().act(observation)


def gate_seeds(match_seed: int, games) -> list[int]:
    """The reset seeds a player has in ``games`` of a match, whatever its seat."""
    from pool_marl.seeding import derive_seed

    return [derive_seed(derive_seed(match_seed, i), seat + 1) for i in games for seat in (0, 1)]


class _Misbehaving(RandomAgent):
    """Misbehaves (``bad()``) on its first decision."""

    def act(self, observation):
        self.bad()
        return super().act(observation)


class SysExit(_Misbehaving):
    """Calls ``sys.exit(0)`` (``SystemExit`` is not an ``Exception``)."""

    name = "sys_exit"

    def bad(self):
        import sys

        sys.exit(0)


class OsExit(_Misbehaving):
    """Ends its process at once: ``os._exit(3)``."""

    name = "os_exit"

    def bad(self):
        import os

        os._exit(3)


class RaisesKeyboardInterrupt(_Misbehaving):
    """Raises ``KeyboardInterrupt`` as if the user had pressed Ctrl-C."""

    name = "keyboard_interrupt"

    def bad(self):
        raise KeyboardInterrupt


class KillsItself(_Misbehaving):
    """Its process is killed (``SIGKILL``, as the OOM killer does)."""

    name = "killed"

    def bad(self):
        import os
        import signal

        os.kill(os.getpid(), signal.SIGKILL)


class NativeFor(_Counting):
    """Spends ``iterations`` of a key derivation (native code, the alarm waits for it)
    in its first decision, and notes how long that took."""

    name = "native_for"

    def __init__(self, seed=None, iterations: int = 4_000_000):
        self.iterations = iterations
        self.native_seconds = None
        super().__init__(seed)

    def act(self, observation):
        self.decisions += 1
        if self.decisions == 1:
            import hashlib

            t0 = time.perf_counter()
            try:  # the alarm's exception is raised right after the native call returns
                hashlib.pbkdf2_hmac("sha256", b"p", b"s", self.iterations)
            finally:
                self.native_seconds = time.perf_counter() - t0
        return super().act(observation)


class TakesCtrlC(RandomAgent):
    """Restores SIGINT's default handler in its worker, then raises KeyboardInterrupt."""

    name = "takes_ctrl_c"

    def act(self, observation):
        import signal

        signal.signal(signal.SIGINT, signal.default_int_handler)
        raise KeyboardInterrupt


def synthetic_record(**fields):
    """A :class:`GameRecord` from the fields a test cares about; the others (seed, noise,
    the table, each shot's action and table after it) filled in with valid values."""
    shots = [{"shooter": int(s["agent"][-1]), "action": [2.0, 90.0, 0.0, 0.0, 0.0], "after": {"cue": [0.5, 0.5]},
              **s} for s in fields.pop("shots", [])]
    base = {"seed": 0, "players": {"player_0": "A", "player_1": "B"},
            "groups": {"player_0": "solid", "player_1": "stripe"}, "rules": "classroom", "noise": True,
            "initial": {"cue": [0.5, 0.5]}, "meta": {"game": 0}}
    return GameRecord.from_dict({**base, **fields, "shots": shots})
