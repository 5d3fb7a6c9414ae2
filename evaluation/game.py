"""Play one game between two policies and keep everything that happened.

A :class:`GameRecord` is one JSON line of a match's records: seeds, seats, groups, the
initial table, and every shot (the action asked for, the noisy action played, the
judged outcome, the table after it, the decision time). It is enough to replay any game
deterministically (see ``pool_marl.replay``) or to recompute every statistic.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from typing import Any

import attrs
import numpy as np

from agents.core import Policy
from evaluation.deadline import DecisionTimeout, decision, player_may_interrupt
from pool_marl.action import parse_action
from pool_marl.rules import EndReason, ShotOutcome
from pool_marl.settings import GameSettings
from pool_marl.table_state import Group

SEATS = ("player_0", "player_1")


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
            "shot"}`` with kind ``error`` (``reset``/``act`` raised, ``SystemExit``
            included), ``timeout`` (over the decision time limit), ``invalid_action``
            (the environment refused the action, e.g. NaN) or ``crash`` (the worker
            process ended during the game: ``os._exit``, a native crash, a kill), and
            the index of the shot it failed to play.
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
    settings: GameSettings,
    *,
    group: str,
    meta: dict[str, Any] | None,
    names: tuple[str, str],
) -> tuple[Any, GameRecord]:
    """The reset environment of a game and its record before the first shot."""
    env = settings.make_env()
    env.reset(seed=seed, options=settings.reset_options(group))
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
    record.end = str(EndReason.FORFEIT)


def failure_of(e: BaseException, seconds: float, limit: float | None) -> tuple[str, str]:
    """(kind, reason) of a decision that raised ``e`` after ``seconds``."""
    if isinstance(e, DecisionTimeout):
        return "timeout", f"decision took {seconds:.3g} s, over the {limit:g} s limit"
    if isinstance(e, KeyboardInterrupt) and not player_may_interrupt():
        raise e  # the user's Ctrl-C: it ends the run, not the game
    if isinstance(e, (SystemExit, KeyboardInterrupt)):
        return "error", f"{_error_text(e)} (the player tried to end the process)"
    return "error", _error_text(e)


def play_game(
    policies: tuple[Policy, Policy],
    seed: int,
    settings: GameSettings | None = None,
    *,
    group: str = "solid",
    meta: dict[str, Any] | None = None,
    names: tuple[str, str] | None = None,
    on_shot: Callable[[ShotOutcome, float], None] | None = None,
) -> GameRecord:
    """Play one game: ``policies[0]`` breaks as ``player_0`` and owns ``group``.

    Each policy is reset with a seed derived from ``seed`` and its seat, so the game is
    a function of ``seed``, ``settings`` (default :class:`GameSettings()`) and the
    policies alone. ``names`` labels the seats (default: each policy's ``name``).
    ``on_shot(outcome, decision_seconds)`` is called after each shot (e.g. to print it).

    A policy loses the game (``end == "forfeit"``, ``forfeit`` says who and why) when its
    ``reset`` or ``act`` raises anything (``SystemExit`` included; ``KeyboardInterrupt``
    too where only a player can raise it, see
    :func:`evaluation.deadline.player_may_interrupt`), runs past
    ``settings.decision_timeout`` (the reason gives the time it really took; see
    :mod:`evaluation.deadline`), or returns an action the environment refuses.
    """
    settings = settings or GameSettings()
    limit = settings.decision_timeout
    env, record = start_game(seed, settings, group=group, meta=meta,
                             names=names or tuple(getattr(p, "name", type(p).__name__) for p in policies))
    raw = env.unwrapped
    for seat, p in enumerate(policies):
        t0 = time.perf_counter()
        try:
            with decision(seat, 0, limit):
                p.reset(derive_seed(seed, seat + 1))
        except BaseException as e:  # noqa: BLE001 - any failure of a player forfeits its game
            kind, reason = failure_of(e, time.perf_counter() - t0, limit)
            forfeit(record, seat, kind, f"reset: {reason}")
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
            with decision(seat, len(record.shots), limit):
                t0 = time.perf_counter()  # the decision itself, not the guard's set-up
                action = policies[seat].act(obs.copy())
                dt = time.perf_counter() - t0
        except BaseException as e:  # noqa: BLE001
            dt = time.perf_counter() - t0
            failure = failure_of(e, dt, limit)
        if failure is None and limit and dt > limit:
            failure = ("timeout", f"decision took {dt:.3g} s, over the {limit:g} s limit")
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
        if on_shot is not None:
            on_shot(o, dt)
        if o.done:
            record.winner = None if o.winner is None else SEATS[o.winner]
            record.end = str(o.end)
    env.close()
    return record
