"""Play one game between two policies and keep everything that happened.

A :class:`GameRecord` is one JSON line of a match's records: seeds, seats, groups, the
initial table, and every shot (the action asked for, the noisy action played, the
judged outcome, the table after it, the decision time). It is enough to replay any game
deterministically (see ``pool_marl.replay``) or to recompute every statistic.
"""

from __future__ import annotations

import time
from typing import Any

import attrs
import numpy as np

from agents.core import Policy
from pool_marl import eight_ball_v0
from pool_marl.table_state import Group

SEATS = ("player_0", "player_1")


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
        forfeit: why a player forfeited (``{"seat", "reason"}``), else None.
        meta: free-form extras (match id, game index, ...).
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
    forfeit: dict[str, str] | None = None
    meta: dict[str, Any] = attrs.field(factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return attrs.asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> GameRecord:
        return cls(**{f.name: d[f.name] for f in attrs.fields(cls) if f.name in d})


def play_game(
    policies: tuple[Policy, Policy],
    seed: int,
    *,
    group: str = "solid",
    noise: bool | float | dict = True,
    rules: str = "classroom",
    layout: dict | None = None,
    meta: dict[str, Any] | None = None,
) -> GameRecord:
    """Play one game: ``policies[0]`` breaks as ``player_0`` and owns ``group``.

    Each policy is reset with a seed derived from ``seed`` and its seat, so the game is
    a function of ``seed`` (and the policies) alone.
    """
    env = eight_ball_v0.env(noise=noise, rules=rules)
    options: dict[str, Any] = {"group": group}
    if layout is not None:
        options["layout"] = layout
    env.reset(seed=seed, options=options)
    raw = env.unwrapped
    for seat, p in enumerate(policies):
        p.reset(derive_seed(seed, seat + 1))
    g0 = Group(group)
    record = GameRecord(
        seed=int(seed),
        players={s: getattr(p, "name", type(p).__name__) for s, p in zip(SEATS, policies)},
        groups={SEATS[0]: str(g0), SEATS[1]: str(g0.other)},
        rules=raw.rules.name,
        noise=raw.noise is not None,
        initial=_layout_json(raw.table_state.to_layout()),
        meta=dict(meta or {}),
    )
    for agent in env.agent_iter():
        obs, _, term, trunc, _ = env.last()
        if term or trunc:
            env.step(None)
            continue
        seat = SEATS.index(agent)
        t0 = time.perf_counter()
        action = policies[seat].act(obs.copy())
        dt = time.perf_counter() - t0
        requested = [float(v) for v in np.ravel(getattr(action, "to_array", lambda: action)())]
        env.step(action)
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
