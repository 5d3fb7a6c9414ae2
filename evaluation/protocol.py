"""The engine protocol (version 1): JSON lines between the referee and a player process.

Every message is one JSON object on one line (UTF-8, at most :data:`MAX_LINE` bytes with
its newline), with a ``type``. ``docs/protocol.md`` is the reference; this module holds
the constants, the encoding, and the referee's checks of what a player sends. A check
that fails raises :class:`ProtocolError`, whose text is the one-line reason of the
player's forfeit.
"""

from __future__ import annotations

import json
import math
import shlex
import shutil
from pathlib import Path
from typing import Any

PROTOCOL = 1
"""The protocol version this referee speaks."""
MAX_LINE = 64 * 1024
"""Bytes a line may take, newline included (an observation line is about 1.5 kB)."""
EXEC = "exec:"
"""The prefix of a player spec that is a command: ``exec:./my_engine --depth 2``."""


class ProtocolError(ValueError):
    """A player sent something the protocol does not allow."""


def encode(message: dict[str, Any]) -> bytes:
    """One line: compact JSON (floats as their shortest exact repr) and a newline."""
    return (json.dumps(message, separators=(",", ":"), allow_nan=False) + "\n").encode()


def decode(line: bytes) -> dict[str, Any]:
    """The message of one line (without its newline); ``NaN`` / ``Infinity`` tokens are
    read (the judge then refuses them as a field that is not finite)."""
    try:
        msg = json.loads(line.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as e:
        raise ProtocolError(f"not a JSON line ({type(e).__name__}: {e}): {_excerpt(line)}") from None
    if not isinstance(msg, dict) or not isinstance(msg.get("type"), str):
        raise ProtocolError(f"expected a JSON object with a \"type\", got {_excerpt(line)}")
    return msg


def _excerpt(line: bytes, n: int = 80) -> str:
    text = line[:n].decode("utf-8", errors="replace")
    return repr(text + ("..." if len(line) > n else ""))


def expect(msg: dict[str, Any], *types: str) -> None:
    """Raise unless ``msg`` is of one of ``types``."""
    if msg["type"] not in types:
        raise ProtocolError(f"expected a {' or '.join(repr(t) for t in types)} message, got {msg['type']!r}")


def check_hello(msg: dict[str, Any]) -> str:
    """The player's name from its ``hello`` (which must speak :data:`PROTOCOL`)."""
    expect(msg, "hello")
    if msg.get("protocol") != PROTOCOL:
        raise ProtocolError(f"protocol version {msg.get('protocol')!r}, this referee speaks {PROTOCOL}")
    name = msg.get("name", "")
    if not isinstance(name, str):
        raise ProtocolError(f"hello: name must be a string, got {name!r}")
    return name


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _numbers(v: Any, n: int, field: str) -> list[float]:
    if not isinstance(v, list) or len(v) != n or not all(_number(x) for x in v):
        raise ProtocolError(f"action: {field} must be a list of {n} numbers, got {json.dumps(v)[:80]}")
    return [float(x) for x in v]


def check_action(msg: dict[str, Any]) -> tuple[list[float], list[float] | None, str | int | None]:
    """``(five numbers, cue or None, pocket or None)`` of an ``action`` message."""
    expect(msg, "action")
    unknown = sorted(set(msg) - {"type", "action", "cue", "pocket"})
    if unknown:
        raise ProtocolError(f"action: unknown keys {unknown}")
    strike = _numbers(msg.get("action"), 5, "action")
    cue = None if msg.get("cue") is None else _numbers(msg["cue"], 2, "cue")
    pocket = msg.get("pocket")
    if pocket is not None and not isinstance(pocket, str) and not (isinstance(pocket, int)
                                                                   and not isinstance(pocket, bool)):
        raise ProtocolError(f"action: pocket must be a pocket id or index, got {pocket!r}")
    return strike, cue, pocket


def finite_or_none(v: float | None) -> float | None:
    """A time for a message: None stays None (JSON ``null``), infinity too."""
    return None if v is None or not math.isfinite(v) else float(v)


def exec_command(spec: str) -> list[str]:
    """The command of an ``exec:`` player spec (split as a shell would, not run by one).

    Raises:
        ValueError: one line, when the command is empty, cannot be split, or names a
            program that is not there.
    """
    text = spec[len(EXEC):] if spec.startswith(EXEC) else spec
    try:
        argv = shlex.split(text)
    except ValueError as e:
        raise ValueError(f"players: cannot read the command of {spec!r} ({e})") from None
    if not argv:
        raise ValueError(f"players: {spec!r} names no command (use exec:PROGRAM [ARGS...])")
    prog = argv[0]
    if shutil.which(prog) is None and not (("/" in prog) and Path(prog).is_file()):
        raise ValueError(f"players: {spec!r}: program {prog!r} not found (or not executable)")
    return argv
