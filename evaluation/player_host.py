"""Host a Python player behind the engine protocol: ``python -m evaluation.player_host SPEC``.

SPEC is anything :func:`agents.make` takes (a registry name, ``module:Class``, a
player directory); ``--params`` its constructor's keyword arguments as JSON, ``--rules``
the game's ruleset. The referee starts one host per player and game
(:class:`evaluation.remote.RemotePlayer`). Everything here runs in the player's
process: building the player, its ``reset`` and ``act``, and turning what ``act``
returns into plain JSON numbers (so an ``__array__`` that raises or sleeps fails on the
player's own clock). What the player prints goes to stderr; stdout carries the
protocol only.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import time
from collections.abc import Mapping
from typing import Any, BinaryIO

import numpy as np

import agents
from agents.core import reset_player
from evaluation import protocol
from evaluation.game import failure_of
from pool_marl.action import FIELDS, Action


def action_message(action: Any) -> dict[str, Any]:
    """What ``act`` returned, as an ``action`` message (five numbers, and the cue
    placement and called pocket when given). Raises ``ValueError`` for anything that
    is not numbers."""
    cue = pocket = None
    if isinstance(action, Action):
        strike: Any = action.to_array()
        cue, pocket = action.cue, action.pocket
    elif isinstance(action, Mapping):
        strike = action["shot"] if "shot" in action else [action[f] for f in FIELDS]
        cue, pocket = action.get("cue"), action.get("pocket")
    else:
        strike = action
    msg: dict[str, Any] = {"type": "action", "action": _numbers(strike, "action")}
    if cue is not None:
        msg["cue"] = _numbers(cue, "cue")
    if pocket is not None:
        msg["pocket"] = int(pocket) if isinstance(pocket, (int, np.integer)) else str(pocket)
    return msg


def _numbers(x: Any, name: str) -> list:
    arr = np.asarray(x)
    if arr.dtype.kind not in "iuf":
        raise ValueError(f"{name}: expected real numbers, got dtype {arr.dtype}")
    return arr.astype(np.float64).tolist()


class _Wire:
    """The protocol's pipe: stdin and a private copy of the original stdout."""

    def __init__(self, inp: BinaryIO, out_fd: int):
        self.inp, self.out = inp, os.fdopen(out_fd, "wb", buffering=0)

    def read(self) -> dict[str, Any] | None:
        line = self.inp.readline()
        return protocol.decode(line.rstrip(b"\n")) if line else None

    def send(self, msg: dict[str, Any]) -> None:
        self.out.write(json.dumps(msg, separators=(",", ":")).encode() + b"\n")


def _error(e: BaseException, t0: float) -> dict[str, Any]:
    return {"type": "error", "reason": failure_of(e, time.perf_counter() - t0, None)[1]}


def serve(spec: str, params: dict[str, Any], rules: str, wire: _Wire) -> int:
    """Answer the referee until ``quit`` or the end of stdin."""
    hello = wire.read()
    if hello is None or hello["type"] != "hello":
        return 2
    t0 = time.perf_counter()
    try:
        policy = agents.make(spec, rules=rules, **params)
        reply: dict[str, Any] = {"type": "hello", "protocol": protocol.PROTOCOL,
                                 "name": str(getattr(policy, "name", type(policy).__name__))}
    except BaseException as e:  # noqa: BLE001 - the player's failure, reported as such
        reply = _error(e, t0)
    wire.send(reply)
    if reply["type"] == "error":
        return 1
    while (msg := wire.read()) is not None:
        kind = msg["type"]
        t0 = time.perf_counter()
        if kind == "quit":
            return 0
        if kind == "new_game":
            try:
                reset_player(policy, msg.get("seed"))
                reply = {"type": "ready"}
            except BaseException as e:  # noqa: BLE001
                reply = _error(e, t0)
        elif kind == "act":
            try:
                reply = action_message(policy.act(np.array(msg["observation"], dtype=np.float64)))
            except BaseException as e:  # noqa: BLE001
                reply = _error(e, t0)
        else:
            continue  # game_over, and what a later protocol version adds
        wire.send(reply)
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m evaluation.player_host", description=__doc__.splitlines()[0])
    ap.add_argument("spec")
    ap.add_argument("--params", default="{}", help="constructor keyword arguments (JSON object)")
    ap.add_argument("--rules", default="classroom")
    args = ap.parse_args(argv)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a terminal's Ctrl-C is the referee's
    out_fd = os.dup(1)
    os.dup2(2, 1)  # the player's prints go to stderr
    sys.stdout = sys.stderr
    return serve(args.spec, json.loads(args.params), args.rules, _Wire(sys.stdin.buffer, out_fd))


if __name__ == "__main__":
    sys.exit(main())
