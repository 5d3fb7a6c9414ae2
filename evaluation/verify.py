"""Audit recorded games: replay each from its seed and its recorded actions through the
same environment and judge, and compare every shot and the result with the record.

A game is a function of its seed, its settings and the actions asked for (the noise
draws come from the game's seed), so a record that was not edited replays: the same
contacts, pockets, fouls, turns and result, the ball positions to within
:data:`POSITION_TOLERANCE` (the physics' last bits differ between CPUs).
``pool-arena verify DIR`` reports the first difference of every game that does not.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import attrs

from evaluation import records as rec_io
from evaluation.config import LeagueConfig, MatchConfig, load_config
from evaluation.game import start_game
from pool_marl.action import Action
from pool_marl.records import GameRecord, ShotRecord
from pool_marl.settings import GameSettings
from pool_marl.table_state import BALL_INDEX, SEATS


POSITION_TOLERANCE = 1e-6
"""Metres a replayed ball position may differ from the recorded one: the physics'
floating-point results differ in their last bits between CPUs (and numpy builds);
every discrete outcome (contacts, pockets, fouls, turn, result) must be identical."""
_LAYOUTS = ("after", "rest")


def _near(want: Any, got: Any) -> bool:
    if not isinstance(want, Mapping) or not isinstance(got, Mapping) or set(want) != set(got):
        return want == got
    return all(len(want[b]) == len(got[b]) and all(abs(float(w) - float(g)) <= POSITION_TOLERANCE
                                                     for w, g in zip(want[b], got[b])) for b in want)


def _first_difference(want: Mapping[str, Any], got: Mapping[str, Any]) -> str | None:
    for key in sorted(set(want) | set(got)):
        if key == "decision_time":
            continue
        same = _near(want.get(key), got.get(key)) if key in _LAYOUTS else want.get(key) == got.get(key)
        if not same:
            return f"{key}: recorded {_short(want.get(key))}, replayed {_short(got.get(key))}"
    return None


def _short(v: Any) -> str:
    text = repr(v)
    return text if len(text) <= 200 else text[:200] + "..."


def verify_record(record: Mapping[str, Any], settings: GameSettings) -> str | None:
    """None if ``record`` replays exactly under ``settings``; else its first difference,
    in one line (``shot 3: pocketed: recorded ..., replayed ...``)."""
    try:
        rec = GameRecord.from_dict(record)
    except (KeyError, TypeError, ValueError) as e:
        return f"not a game record ({type(e).__name__}: {e})"
    max_events = rec.meta.get("max_events", settings.max_events)
    settings = attrs.evolve(settings, max_events=max_events)
    env, fresh = start_game(rec.seed, settings, group=rec.groups[SEATS[0]], meta=None,
                            names=(rec.players[SEATS[0]], rec.players[SEATS[1]]))
    try:
        if (rec.rules, rec.noise, rec.groups) != (fresh.rules, fresh.noise, fresh.groups):
            return (f"settings: recorded rules {rec.rules}, noise {rec.noise}, groups {rec.groups}; "
                    f"the run's are {fresh.rules}, {fresh.noise}, {fresh.groups}")
        if json.loads(json.dumps(fresh.to_dict()["initial"])) != record.get("initial"):
            return "initial: the recorded table is not the game's rack or layout"
        if rec.forfeit is not None and rec.forfeit.shots_lost:
            return None  # its shots were lost with its worker: only the rack is left to check
        raw = env.unwrapped
        for k, shot in enumerate(rec.shots):
            if not raw.agents or raw.agent_selection != SEATS[shot.shooter]:
                who = raw.agent_selection if raw.agents else "nobody (the game was over)"
                return f"shot {k}: recorded {SEATS[shot.shooter]} shooting, the replay has {who} to shoot"
            asked = shot.before_noise
            env.step(Action(*asked.to_array().tolist(), cue=shot.action.cue, pocket=shot.action.pocket))
            got = json.loads(json.dumps(ShotRecord.from_outcome(raw.last_outcome, shot.decision_time).to_dict()))
            if (diff := _first_difference(record["shots"][k], got)) is not None:
                return f"shot {k}: {diff}"
            _snap(raw, record["shots"][k]["after"])
        over = raw.last_outcome is not None and raw.last_outcome.done
        if rec.forfeit is not None:
            if over:
                return f"forfeit: recorded after shot {len(rec.shots)}, but the game was over by then"
            if rec.forfeit.shot != len(rec.shots) or rec.winner != SEATS[1 - SEATS.index(rec.forfeit.seat)]:
                return f"forfeit: recorded at shot {rec.forfeit.shot} with winner {rec.winner}, inconsistent"
            return None
        outcome = raw.last_outcome
        want = (rec.end, rec.winner)
        got_result = (None, None) if outcome is None or not outcome.done else (
            str(outcome.end), None if outcome.winner is None else SEATS[outcome.winner])
        if want != got_result:
            return f"result: recorded {want}, replayed {got_result}"
        return None
    except (ValueError, TypeError) as e:
        return f"replay refused a recorded action ({type(e).__name__}: {e})"
    finally:
        env.close()


def _snap(raw: Any, after: Mapping[str, Any]) -> None:
    """Put the balls where the record says this shot left them (they are within the
    tolerance): each shot is checked from its recorded start, so last-bit differences
    of one shot do not grow, through the game's chaos, into another shot's difference."""
    state = raw.table_state
    xy = state.xy.copy()
    for ball, pos in after.items():
        xy[BALL_INDEX[ball]] = (float(pos[0]), float(pos[1]))
    raw.state_ = state.with_balls(xy, state.pocketed.copy())


@attrs.frozen
class Audit:
    """What :func:`verify_folder` found: games checked and the differences."""

    checked: int
    differences: tuple[tuple[str, int, str], ...]  # (match folder, game index, first difference)


def _matches(folder: Path) -> Iterator[tuple[Path, MatchConfig]]:
    config = load_config(folder)
    if isinstance(config, LeagueConfig):
        for i, j in config.pairs():
            sub = folder / config.pair_dir(i, j)
            if (sub / rec_io.RECORDS).exists():
                yield sub, config.match(i, j)
    else:
        yield folder, config


def verify_folder(folder: str | Path) -> Audit:
    """Replay every recorded game of a match or league folder."""
    checked, diffs = 0, []
    for sub, config in _matches(Path(folder)):
        for i, record in sorted(rec_io.unique_by_game(rec_io.read_records(sub / rec_io.RECORDS)).items()):
            checked += 1
            if (diff := verify_record(record, config.settings)) is not None:
                diffs.append((str(sub), i, diff))
    return Audit(checked, tuple(diffs))
