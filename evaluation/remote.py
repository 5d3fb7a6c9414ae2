"""A player in a process of its own, seen by the referee as a Policy.

:class:`RemotePlayer` starts the player's process (see :mod:`evaluation.sandbox`),
speaks the engine protocol to it (:mod:`evaluation.protocol`, ``docs/protocol.md``) and
gives :func:`evaluation.game.play_game` what an in-process player would: ``reset`` and
``act``. The referee measures every wait itself (a decision's time runs from writing
``act`` to reading the whole reply), bounded by the decision that is running
(:func:`evaluation.deadline.current`). Whatever the player does wrong (silence, a bad
or oversized line, an exit, an action of the wrong shape) raises
:class:`~evaluation.game.PlayerFailure` or :class:`~evaluation.deadline.DecisionTimeout`
in the referee, which play_game records as that player's forfeit.
"""

from __future__ import annotations

import contextlib
import os
import select
import subprocess
import time
from pathlib import Path
from typing import Any

import numpy as np

from evaluation import protocol, zygote
from evaluation.deadline import DecisionTimeout, current
from evaluation.game import PlayerFailure
from evaluation.protocol import ProtocolError
from evaluation.sandbox import Isolation, describe_exit, end, player_env
from evaluation.settings import GameSettings

LOG_CAP = 64 * 1024
"""Bytes of a player's stderr kept per game (the rest is counted, not kept)."""


class RemotePlayer:
    """A player process behind the protocol (one per player and game).

    Args:
        argv: the player's command.
        seat: its seat (0 breaks).
        settings: the game's settings (rules, noise, limits: sent in ``new_game``).
        isolation: how the process runs.
        label: the name in records (``name`` of this proxy).
        protect: folders the player may not write (in namespaces): the run's.
    """

    def __init__(self, argv: list[str], seat: int, settings: GameSettings, isolation: Isolation, label: str,
                 protect: list[str] | None = None):
        self.argv, self.seat, self.settings, self.isolation = list(argv), seat, settings, isolation
        self.protect = list(protect or [])
        self.name = label
        self.player_name = ""
        self.proc: subprocess.Popen | zygote.ForkedPlayer | None = None
        self._buf = b""
        self._log = bytearray()
        self._dropped = 0
        self._err_open = True
        self.notes: list[str] = []

    # -- the process -------------------------------------------------------------
    def start(self) -> None:
        """Start the process and exchange ``hello`` (within ``isolation.startup_timeout``)."""
        limit = self.isolation.startup_timeout
        deadline = time.monotonic() + limit
        try:
            if zygote.hosts(self.argv, self.isolation.uses_namespaces()):  # a fork of a pre-imported host
                self.proc = zygote.spawn(self.argv, player_env(), self.protect, self.isolation.memory_mb, deadline)
            else:
                self.proc = self.isolation.spawn(self.argv, player_env(), self.protect)
        except TimeoutError:
            raise PlayerFailure("timeout", f"no hello within the {limit:g} s to start") from None
        except OSError as e:
            raise PlayerFailure("crash", f"the player's process could not start ({e})") from None
        assert self.proc.stdin is not None
        os.set_blocking(self.proc.stdin.fileno(), False)  # a player that does not read cannot block the referee
        try:
            self._send({"type": "hello", "protocol": protocol.PROTOCOL}, deadline)
            msg = self._receive(deadline, "hello")
        except DecisionTimeout:
            raise PlayerFailure("timeout", f"no hello within the {limit:g} s to start") from None
        if msg["type"] == "error":
            raise PlayerFailure("error", _reason(msg))
        try:
            self.player_name = protocol.check_hello(msg)
        except ProtocolError as e:
            raise self._bad(e) from None

    def close(self, record: Any = None) -> None:
        """Tell the player the result (``game_over``) and ``quit``; after a short grace,
        end its process and everything it started."""
        if self.proc is None:
            return
        grace = 0.0
        if self.proc.poll() is None:
            deadline = time.monotonic() + 0.5
            with contextlib.suppress(PlayerFailure, DecisionTimeout, OSError, ValueError):
                if record is not None:
                    winner = None if record.winner is None else int(record.winner[-1])
                    self._send({"type": "game_over", "winner": winner, "end": record.end}, deadline)
                self._send({"type": "quit"}, deadline)
            grace = max(0.0, deadline - time.monotonic())
        end(self.proc, grace=grace)
        self._drain_stderr()

    def log(self) -> str:
        """What the player wrote to stderr this game (capped) and the referee's notes."""
        text = self._log.decode("utf-8", errors="replace")
        if self._dropped:
            text += f"\n[{self._dropped} more bytes of stderr not kept]\n"
        return text + "".join(f"[referee] {n}\n" for n in self.notes)

    # -- Policy ------------------------------------------------------------------
    def reset(self, seed: int | None = None) -> None:
        noise = self.settings.game.noise
        self._send({"type": "new_game", "seed": seed, "seat": self.seat, "rules": self.settings.game.rules_name,
                    "noise": None if noise is None else dict(zip(("V0", "phi", "theta", "a", "b"), noise.sigma)),
                    "decision_timeout": self.settings.decision_timeout,
                    "time_per_game": self.settings.time_per_game}, _deadline())
        msg = self._receive(_deadline(), "ready")
        if msg["type"] == "error":
            raise PlayerFailure("error", _reason(msg))

    def act(self, observation: np.ndarray) -> Any:
        now = current()
        shot, left = (now[1], now[2]) if now is not None else (0, None)
        self._send({"type": "act", "shot": shot, "observation": np.asarray(observation, dtype=np.float64).tolist(),
                    "time_left": protocol.finite_or_none(left)}, _deadline())
        msg = self._receive(_deadline(), "action")
        if msg["type"] == "error":
            raise PlayerFailure("error", _reason(msg))
        try:
            strike, cue, pocket = protocol.check_action(msg)
        except ProtocolError as e:
            raise self._bad(e) from None
        arr = np.array(strike, dtype=np.float64)
        if self.settings.game.rules_name == "classroom" and cue is None and pocket is None:
            return arr
        out: dict[str, Any] = {"shot": arr}
        if cue is not None:
            out["cue"] = tuple(cue)
        if pocket is not None:
            out["pocket"] = pocket
        return out

    # -- the pipe ----------------------------------------------------------------
    def _send(self, message: dict[str, Any], deadline: float | None) -> None:
        """Write one message, by ``deadline`` (``DecisionTimeout`` if the player does not read)."""
        assert self.proc is not None and self.proc.stdin is not None
        data, fd = protocol.encode(message), self.proc.stdin.fileno()
        while data:
            wait = None if deadline is None else deadline - time.monotonic()
            if wait is not None and wait <= 0:
                raise DecisionTimeout("the player does not read its input")
            _, writable, _ = select.select([], [fd], [], wait)
            if not writable:
                continue
            try:
                data = data[os.write(fd, data):]
            except BlockingIOError:
                continue
            except OSError:
                raise self._gone("before it read the referee's message") from None

    def _receive(self, deadline: float | None, kind: str) -> dict[str, Any]:
        """The next message (``kind`` or an ``error``), read until ``deadline``."""
        assert self.proc is not None and self.proc.stdout is not None and self.proc.stderr is not None
        out, err = self.proc.stdout.fileno(), self.proc.stderr.fileno()
        while b"\n" not in self._buf:
            if len(self._buf) >= protocol.MAX_LINE:
                raise self._bad(ProtocolError(f"a line over {protocol.MAX_LINE} bytes"))
            wait = None if deadline is None else deadline - time.monotonic()
            if wait is not None and wait <= 0:
                raise DecisionTimeout(f"no {kind!r} reply in time")
            ready, _, _ = select.select([out, err] if self._err_open else [out], [], [], wait)
            if err in ready:
                chunk = os.read(err, 65536)
                self._err_open = bool(chunk)
                self._keep(chunk)
            if out in ready:
                chunk = os.read(out, 65536)
                if not chunk:
                    raise self._gone(f"while the referee waited for {kind!r}")
                self._buf += chunk
        line, _, self._buf = self._buf.partition(b"\n")
        if len(line) + 1 > protocol.MAX_LINE:
            raise self._bad(ProtocolError(f"a line over {protocol.MAX_LINE} bytes"))
        try:
            msg = protocol.decode(line)
            protocol.expect(msg, kind, "error")
        except ProtocolError as e:
            raise self._bad(e) from None
        return msg

    def _keep(self, chunk: bytes) -> None:
        room = LOG_CAP - len(self._log)
        self._log += chunk[:max(room, 0)]
        self._dropped += max(len(chunk) - max(room, 0), 0)

    def _drain_stderr(self) -> None:
        with contextlib.suppress(OSError, ValueError, AttributeError):
            while chunk := os.read(self.proc.stderr.fileno(), 65536):
                self._keep(chunk)

    def _bad(self, e: ProtocolError) -> PlayerFailure:
        self.notes.append(f"protocol: {e}")
        return PlayerFailure("invalid_action", f"protocol: {e}")

    def _gone(self, when: str) -> PlayerFailure:
        assert self.proc is not None
        with contextlib.suppress(subprocess.TimeoutExpired):
            self.proc.wait(timeout=1.0)
        how = describe_exit(self.proc.poll())
        self._drain_stderr()
        last = [ln for ln in self._log.decode("utf-8", errors="replace").splitlines() if ln.strip()][-1:]
        said = f"; its last stderr line: {last[0][:200]}" if last else ""
        return PlayerFailure("crash", f"the player's process ended {when} ({how}){said}")


def _deadline() -> float | None:
    """The monotonic time the running decision must end by (None: no limit)."""
    now = current()
    return None if now is None or now[2] is None else time.monotonic() + now[2]


def _reason(msg: dict[str, Any]) -> str:
    reason = msg.get("reason")
    return str(reason)[:500] if reason else "the player reported an error"


def write_log(folder: str | Path, game: int, seat_name: str, label: str, text: str) -> Path | None:
    """Keep a player's log of one game as ``FOLDER/game-<k>.<seat>.log`` (if it has one)."""
    if not text:
        return None
    path = Path(folder) / f"game-{game:05d}.{seat_name}.log"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(f"# {label}, {seat_name}, game {game}\n{text}")
    return path
