"""Play one game between two policies and keep everything that happened.

A :class:`GameRecord` is one JSON line of a match's records: seeds, seats, groups, the
initial table, and every shot (the action asked for, the noisy action played, the
judged outcome, the table after it, the decision time). It is enough to replay any game
deterministically (see ``pool_marl.replay``) or to recompute every statistic.
"""

from __future__ import annotations

import contextlib
import faulthandler
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterator
from typing import Any

import attrs
import numpy as np

from agents.core import Policy
from pool_marl import eight_ball_v0
from pool_marl.action import parse_action
from pool_marl.table_state import Group

SEATS = ("player_0", "player_1")
DECISION_TIMEOUT = 60.0
"""Default per-decision time limit (s): a player over it forfeits the game."""


class DecisionTimeout(BaseException):
    """Raised inside a policy's ``act`` when it runs past the decision time limit.

    A ``BaseException`` so that a policy's own ``except Exception`` cannot swallow it.
    """


StallGuard = Callable[[str, int, float], None]
"""``guard(seat, shot, seconds)``: called before each bounded decision (see
:func:`set_stall_guard`)."""

_stall_guard: tuple[StallGuard, float, Any] | None = None


def set_stall_guard(mark: StallGuard | None, grace: float = 5.0, file: Any = None) -> None:
    """In a worker process: before each decision call ``mark(seat, shot, timeout)``
    and arm a native watchdog that ends the whole process if the decision has not
    returned ``grace`` seconds after its time limit (a policy stuck in native code,
    where the alarm cannot reach it), after writing the stuck thread's traceback to
    ``file`` (default stderr). The pool then records that game as a forfeit.
    """
    global _stall_guard
    _stall_guard = None if mark is None else (mark, float(grace), file or sys.stderr)


@contextlib.contextmanager
def _deadline(seconds: float | None, seat: str = "", shot: int = 0) -> Iterator[None]:
    """Interrupt the block with :class:`DecisionTimeout` after ``seconds`` (SIGALRM).

    Only possible in the main thread of a process (where the evaluator's workers run
    games); elsewhere the block runs unbounded and the caller checks the elapsed time
    afterwards. Code stuck in native code is interrupted when it returns to Python;
    in a worker with a stall guard, a native watchdog ends the process after the grace.
    """
    if not seconds or seconds <= 0 or threading.current_thread() is not threading.main_thread():
        yield
        return

    def _alarm(signum, frame):
        raise DecisionTimeout(f"decision exceeded {seconds:g} s")

    guard = _stall_guard
    if guard is not None:
        guard[0](seat, shot, seconds)
        faulthandler.dump_traceback_later(seconds + guard[1], exit=True, file=guard[2])
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        if guard is not None:
            faulthandler.cancel_dump_traceback_later()


def _error_text(e: BaseException) -> str:
    last = traceback.extract_tb(e.__traceback__)[-1:] if e.__traceback__ else []
    where = f" at {last[0].filename}:{last[0].lineno}" if last else ""
    return f"{type(e).__name__}: {e}{where}"


def derive_seed(*keys: int) -> int:
    """A 32-bit seed from integer keys (e.g. ``(match_seed, game_index)``)."""
    return int(np.random.SeedSequence([int(k) for k in keys]).generate_state(1)[0])


def _layout_json(layout: dict[str, tuple[float, float]]) -> dict[str, list[float]]:
    return {b: [float(x), float(y)] for b, (x, y) in layout.items()}


@attrs.define
class GameRecord:
    """One finished game.

    Attributes:
        seed: the game seed (the environment's reset seed; players' seeds derive from it).
        players: seat (``player_0`` breaks) -> player label.
        groups: seat -> ``"solid"`` / ``"stripe"``.
        rules: ruleset name. noise: whether execution noise was on.
        initial: ball id -> [x, y] at the start (the rack).
        shots: one dict a shot: ``to_info()`` of the judged outcome plus ``agent``
            (the seat), ``requested`` (the action asked for), ``decision_time`` (s),
            ``after`` (ball id -> [x, y] once the shot is judged, i.e. restored on a
            foul) and ``rest`` (where the balls physically stopped).
        winner: the winning seat, or None for a draw.
        end: the EndReason value (``eight_legal``, ``shot_limit``, ``forfeit`` ...).
        forfeit: why a player forfeited, else None: ``{"seat", "reason", "kind",
            "shot"}`` with kind ``error`` (``act`` raised), ``timeout`` (over the
            decision time limit) or ``invalid_action`` (the environment refused the
            action, e.g. NaN), and the index of the shot it failed to play.
        meta: free-form extras. A match's records hold ``game`` (the index in the
            match), ``match_seed``, ``agents`` (the two labels in match order),
            ``breaker_agent`` (which of them sits in ``player_0``) and ``timing``
            (``wall_s``, ``cpu_s``, ``pid`` of the worker; differs between runs).
    """

    seed: int
    players: dict[str, str]
    groups: dict[str, str]
    rules: str
    noise: bool
    initial: dict[str, list[float]]
    shots: list[dict[str, Any]] = attrs.field(factory=list)
    winner: str | None = None
    end: str | None = None
    forfeit: dict[str, Any] | None = None
    meta: dict[str, Any] = attrs.field(factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return attrs.asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> GameRecord:
        return cls(**{f.name: d[f.name] for f in attrs.fields(cls) if f.name in d})


def start_game(
    seed: int,
    *,
    group: str,
    noise: bool | float | dict,
    rules: str,
    layout: dict | None,
    meta: dict[str, Any] | None,
    names: tuple[str, str],
) -> tuple[Any, GameRecord]:
    """The reset environment of a game and its record before the first shot."""
    env = eight_ball_v0.env(noise=noise, rules=rules)
    options: dict[str, Any] = {"group": group}
    if layout is not None:
        options["layout"] = layout
    env.reset(seed=seed, options=options)
    raw = env.unwrapped
    g0 = Group(group)
    record = GameRecord(
        seed=int(seed),
        players=dict(zip(SEATS, names)),
        groups={SEATS[0]: str(g0), SEATS[1]: str(g0.other)},
        rules=raw.rules.name,
        noise=raw.noise is not None,
        initial=_layout_json(raw.table_state.to_layout()),
        meta={**(meta or {}), "max_events": raw.max_events},  # what a replay must use
    )
    return env, record


def forfeit(record: GameRecord, seat: int, kind: str, reason: str) -> None:
    """End ``record`` as a forfeit by ``seat`` (0/1): the other seat wins."""
    record.forfeit = {"seat": SEATS[seat], "reason": reason, "kind": kind, "shot": len(record.shots)}
    record.winner = SEATS[1 - seat]
    record.end = "forfeit"


def play_game(
    policies: tuple[Policy, Policy],
    seed: int,
    *,
    group: str = "solid",
    noise: bool | float | dict = True,
    rules: str = "classroom",
    layout: dict | None = None,
    meta: dict[str, Any] | None = None,
    decision_timeout: float | None = DECISION_TIMEOUT,
    names: tuple[str, str] | None = None,
) -> GameRecord:
    """Play one game: ``policies[0]`` breaks as ``player_0`` and owns ``group``.

    Each policy is reset with a seed derived from ``seed`` and its seat, so the game is
    a function of ``seed`` (and the policies) alone.

    A policy whose ``act`` raises, runs past ``decision_timeout`` seconds (None: no
    limit) or returns an action the environment refuses loses the game: ``end`` is
    ``"forfeit"`` and ``forfeit`` says who and why. ``names`` labels the seats in the
    record (default: each policy's ``name``).
    """
    env, record = start_game(seed, group=group, noise=noise, rules=rules, layout=layout, meta=meta,
                             names=names or tuple(getattr(p, "name", type(p).__name__) for p in policies))
    raw = env.unwrapped
    for seat, p in enumerate(policies):
        try:
            with _deadline(decision_timeout, SEATS[seat], 0):
                p.reset(derive_seed(seed, seat + 1))
        except (Exception, DecisionTimeout) as e:  # noqa: BLE001
            kind = "timeout" if isinstance(e, DecisionTimeout) else "error"
            forfeit(record, seat, kind, f"reset: {_error_text(e)}")
            env.close()
            return record
    for agent in env.agent_iter():
        obs, _, term, trunc, _ = env.last()
        if term or trunc:
            env.step(None)
            continue
        seat = SEATS.index(agent)
        failure: tuple[str, str] | None = None
        t0 = time.perf_counter()
        try:
            with _deadline(decision_timeout, agent, len(record.shots)):
                t0 = time.perf_counter()  # the decision itself, not the guard's set-up
                action = policies[seat].act(obs.copy())
                dt = time.perf_counter() - t0
        except DecisionTimeout as e:
            failure = ("timeout", str(e))
        except Exception as e:  # noqa: BLE001 - any policy error forfeits the game
            failure = ("error", _error_text(e))
        if failure is not None:
            dt = time.perf_counter() - t0
        if failure is None and decision_timeout and dt > decision_timeout:
            failure = ("timeout", f"decision took {dt:.3g} s > {decision_timeout:g} s")
        if failure is None:
            try:
                requested = [float(v) for v in parse_action(action)]
                env.step(action)
            except (ValueError, TypeError) as e:
                failure = ("invalid_action", _error_text(e))
        if failure is not None:
            forfeit(record, seat, *failure)
            break
        o = raw.last_outcome
        shot = o.to_info()
        shot.update(
            agent=agent,
            requested=requested,
            decision_time=dt,
            after=_layout_json(o.next_state.to_layout()),
            rest=_layout_json(o.shot.final.to_layout()),
        )
        record.shots.append(shot)
        if o.done:
            record.winner = None if o.winner is None else SEATS[o.winner]
            record.end = str(o.end)
    env.close()
    return record
