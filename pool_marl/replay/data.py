"""A recorded game turned into what the replay page animates.

Every shot is re-simulated from the recorded table before it (the ``initial`` layout for
the first shot, then the previous shot's ``after``; under ball in hand with the cue ball
where it was ``placed``) with the recorded *played* action and no noise: pooltool is deterministic, so this is the shot that was played. Its
trajectory is sampled every ``dt`` seconds (:func:`pool_marl.render.sample_shot`), and
the re-simulated resting positions are checked against the recorded ``rest``.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np

from pool_marl.physics import MAX_EVENTS
from pool_marl.records import GameRecord, Layout, ShotRecord
from pool_marl.render import DT, simulate_trajectory, table_geometry
from pool_marl.render.style import palette
from pool_marl.table_state import BALL_IDS, SEATS, SOLIDS, STRIPES, R, TableState

REST_TOLERANCE = 1e-9
"""Largest difference (m) allowed between a re-simulated and a recorded resting position."""
UNITS = 1e5
"""Trajectory samples are stored as integers in 1e-5 m (0.01 mm)."""


def rest_error(final: Mapping[str, Any], rest: Mapping[str, Any]) -> float:
    """Largest position difference between two ``{ball: [x, y]}`` tables (inf if the
    sets of balls on the table differ)."""
    if set(final) != set(rest):
        return float("inf")
    diffs = [abs(a - b) for k in final for a, b in zip(final[k], rest[k])]
    return float(max(diffs, default=0.0))


def _left(layout: Mapping[str, Any]) -> dict[str, int]:
    return {
        "solid": sum(b in layout for b in SOLIDS),
        "stripe": sum(b in layout for b in STRIPES),
        "8": int("8" in layout),
    }


def _shot_entry(k: int, shot: ShotRecord, before: Layout, players: Mapping[str, str], dt: float,
                max_events: int) -> dict[str, Any]:
    placed = None if shot.placed is None else list(shot.placed)
    if placed is not None:  # ball in hand (standard rules): the cue ball where it was placed
        before = {**before, "cue": shot.placed}
    state = TableState.from_layout(before, validate=False)
    events, tr = simulate_trajectory(state, shot.action, dt=dt, max_events=max_events)
    final = {b: list(p) for b, p in events.final.to_layout().items()}
    err = None if shot.rest is None else rest_error(final, shot.rest)
    tracks, pocketed_frame = {}, {}
    for b in tr.moved():
        path = tr.path(b)
        if b not in tr.pocketed_frame:  # drop the frames after it stopped
            still = np.flatnonzero(np.abs(path - path[-1]).max(axis=1) > 0)
            path = path[: (still[-1] + 2) if len(still) else 1]
        else:
            pocketed_frame[b] = tr.pocketed_frame[b]
        tracks[b] = np.rint(path * UNITS).astype(np.int64).ravel().tolist()
    d = shot.to_dict()
    return {
        "n": k + 1,
        "agent": shot.agent,
        "player": players.get(shot.agent, shot.agent),
        "action": d["action"],
        "requested": d["requested"],
        "placed": placed,
        "called": shot.called,
        "first_contact": shot.first_contact,
        "pocketed": d["pocketed"],
        "fouls": d["fouls"],
        "keeps_turn": shot.keeps_turn,
        "end": shot.end,
        "winner": shot.winner,
        "error": shot.error,
        "after": d["after"],
        "left": _left(shot.after),
        "dt": dt,
        "duration": tr.duration,
        "n_frames": tr.n_frames,
        "tracks": tracks,
        "pocketed_frame": pocketed_frame,
        "rest_error": err,
    }


def replay_data(record: GameRecord | Mapping[str, Any], *, dt: float = DT,
                max_events: int | None = None) -> dict:
    """Everything the replay page needs, as plain JSON-able data.

    Args:
        record: a :class:`GameRecord`, or its dict (read with ``GameRecord.from_dict``).
        dt: the trajectory sampling step (s).
        max_events: the event cap the game was played with (default: the record's
            ``meta["max_events"]``, else the environment's default).

    Returns:
        ``{"table", "palette", "game", "initial", "shots", "warnings"}``; each shot holds
        its trajectory (``tracks``: ball -> flat ``[x0, y0, x1, y1, ...]`` in 1e-5 m, the
        balls that moved only), its ``after`` table and its ``rest_error``.
    """
    record = GameRecord.from_dict(record)
    d = record.to_dict()
    cap = int(max_events if max_events is not None else record.meta.get("max_events", MAX_EVENTS))
    before = record.initial
    shots, notes = [], []
    for k, shot in enumerate(record.shots):
        entry = _shot_entry(k, shot, before, record.players, dt, cap)
        if entry["rest_error"] is not None and not entry["rest_error"] <= REST_TOLERANCE:
            notes.append(f"shot {k + 1}: re-simulated rest differs from the record by "
                         f"{entry['rest_error']:.3g} m")
        shots.append(entry)
        before = shot.after
    for n in notes:
        warnings.warn("replay: " + n, stacklevel=2)
    game = {k: d[k] for k in ("seed", "players", "groups", "rules", "noise", "winner", "end", "forfeit", "meta")}
    decided = [s.groups_after for s in record.shots if s.groups_after is not None]
    if decided or record.rules == "standard":  # groups decided at the table: the ones played to the end
        game["groups"] = {seat: g for seat, g in zip(SEATS, decided[-1] if decided else (None, None))}
    return {
        "table": table_geometry().to_dict() | {"R": float(R)},
        "palette": palette(),
        "balls": list(BALL_IDS),
        "units": UNITS,
        "game": game,
        "initial": d["initial"],
        "initial_left": _left(record.initial),
        "shots": shots,
        "warnings": notes,
    }
