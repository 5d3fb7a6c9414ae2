"""Play one game between two policies and keep everything that happened in a
:class:`~pool_marl.records.GameRecord` (one JSON line of a match's records)."""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from typing import Any


from agents.core import Policy, reset_player
from evaluation.deadline import DecisionTimeout, decision, player_may_interrupt
from pool_marl import eight_ball_v0
from pool_marl.records import GameRecord
from pool_marl.rules import ShotOutcome
from pool_marl.seeding import derive_seed
from evaluation.settings import GameSettings
from pool_marl.table_state import SEATS, Group


def _error_text(e: BaseException) -> str:
    last = traceback.extract_tb(e.__traceback__)[-1:] if e.__traceback__ else []
    where = f" at {last[0].filename}:{last[0].lineno}" if last else ""
    return f"{type(e).__name__}: {e}{where}"


class PlayerFailure(Exception):
    """A player's failure as its proxy saw it (see :mod:`evaluation.remote`): the
    forfeit ``kind`` (``error``, ``crash``, ``invalid_action``) and its one-line reason."""

    def __init__(self, kind: str, reason: str):
        super().__init__(reason)
        self.kind, self.reason = kind, reason


def start_game(
    seed: int,
    settings: GameSettings,
    *,
    group: str,
    meta: dict[str, Any] | None,
    names: tuple[str, str],
) -> tuple[Any, GameRecord]:
    """The reset environment of a game and its record before the first shot."""
    env = eight_ball_v0.env(config=settings.game)
    env.reset(seed=seed, options={"group": group})  # the layout: the config's
    raw = env.unwrapped
    g0 = Group(group)
    meta = {**(meta or {}), "max_events": raw.max_events}  # the cap a replay must use
    record = GameRecord.start(seed, names, (str(g0), str(g0.other)), raw.rules.name, raw.noise is not None,
                              raw.table_state, meta)
    return env, record


def forfeit(record: GameRecord, seat: int, kind: str, reason: str, **where: Any) -> None:
    """End ``record`` as a forfeit by ``seat`` (0/1): the other seat wins (see
    :meth:`GameRecord.set_forfeit`)."""
    record.set_forfeit(seat, kind, reason, **where)


def failure_of(e: BaseException, seconds: float, limit: float | None) -> tuple[str, str]:
    """(kind, reason) of a decision that raised ``e`` after ``seconds``."""
    if isinstance(e, DecisionTimeout):
        return "timeout", f"decision took {seconds:.3g} s, over the {limit:g} s limit"
    if isinstance(e, PlayerFailure):
        return e.kind, e.reason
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

    A policy needs only ``act``; ``reset`` and ``name`` are used where it has them. It
    loses the game (``end == "forfeit"``, ``forfeit`` says who and why) when its
    ``reset`` or ``act`` raises anything (``SystemExit`` included; ``KeyboardInterrupt``
    too where only a player can raise it, see
    :func:`evaluation.deadline.player_may_interrupt`), runs past
    ``settings.decision_timeout`` (the reason gives the time it really took; see
    :mod:`evaluation.deadline`), runs out of its game clock (``settings.time_per_game``,
    the sum of its ``act`` times), or returns an action the environment refuses.
    """
    settings = settings or GameSettings()
    limit, clock = settings.decision_timeout, settings.time_per_game
    used = [0.0, 0.0]
    env, record = start_game(seed, settings, group=group, meta=meta,
                             names=names or tuple(getattr(p, "name", type(p).__name__) for p in policies))
    raw = env.unwrapped
    for seat, p in enumerate(policies):
        t0 = time.perf_counter()
        try:
            with decision(seat, 0, limit):
                reset_player(p, derive_seed(seed, seat + 1))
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
        left = None if clock is None else clock - used[seat]
        by_clock = left is not None and (limit is None or left < limit)
        bound = left if by_clock else limit
        t0 = time.perf_counter()
        try:
            with decision(seat, len(record.shots), bound):
                t0 = time.perf_counter()  # the decision itself, not the guard's set-up
                action = policies[seat].act(obs.copy())
                dt = time.perf_counter() - t0
        except BaseException as e:  # noqa: BLE001
            dt = time.perf_counter() - t0
            failure = failure_of(e, dt, bound)
        used[seat] += dt
        timed_out = failure is not None and failure[0] == "timeout"
        if clock is not None and (used[seat] >= clock and failure is None or timed_out and by_clock):
            failure = ("timeout", f"game clock: decisions took {used[seat]:.3g} s in all, "
                                  f"over the {clock:g} s per game")
        elif failure is None and limit and dt > limit:
            failure = ("timeout", f"decision took {dt:.3g} s, over the {limit:g} s limit")
        if failure is None:
            try:
                env.step(action)
            except (ValueError, TypeError) as e:
                failure = ("invalid_action", _error_text(e))
        if failure is not None:
            forfeit(record, seat, *failure)
            break
        record.add_shot(raw.last_outcome, dt)
        if on_shot is not None:
            on_shot(raw.last_outcome, dt)
    env.close()
    return record
