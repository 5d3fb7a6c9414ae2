"""Audited records: every recorded game replayed through the referee's judge.

``pool-arena verify DIR`` re-plays each game of a match folder (or of every pair of a
league folder) from what its record holds: the game seed gives the rack and the noise
generator, exactly as the environment's ``reset(seed)`` does; then every shot's
*requested* action is played through :func:`pool_marl.play_shot` (the environment's one
shot path) with noise drawn from that generator. Two things are checked at once:

- the noise: the action the replay plays (requested + the seeded draw, clipped) must be
  the recorded *played* action, so a record cannot claim a luckier shot than the seed
  gave;
- the physics and the judge: the played action must give the recorded outcome (first
  contact, pocketed balls, fouls, whether the shooter keeps the table, groups, the end
  and winner, where the balls stopped and the table after it), and the game must end
  where and how the record says.

Each shot starts from the table the record says it started from (the previous shot's
``after``, itself checked against the replay within :data:`TOLERANCE`), with the turn,
groups and counts of the replay: a last-bit difference between the build that played
the game and the one verifying it then stays a last-bit difference, instead of growing
shot after shot into another game.

The environment is portable across machines (docs/environment.md, "Same seed, same
game"), so a folder verifies anywhere the lock's dependencies are installed. A record
that kept no requested action, or a game played without noise, is replayed from its
played actions (physics and judge only). A forfeited game is checked up to the forfeit
(the game must still be on when it was forfeited). Players are never run: a replay
costs the physics only.

The first difference of a game is reported as :class:`Difference` (game index, shot
number, field, recorded and replayed values).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from evaluation.config import LeagueConfig, MatchConfig, load_config
from evaluation.records import read_records
from pool_marl import eight_ball_v0
from pool_marl.records import GameRecord, ShotRecord
from pool_marl.rules import ShotOutcome
from evaluation.settings import GameSettings
from pool_marl.shot import play_shot
from pool_marl.table_state import BALL_INDEX, SEATS, TableState

TOLERANCE = 1e-9
"""Largest difference allowed between a recorded and a replayed number (positions in m,
action fields): the replay is bit-identical where the environment is, the tolerance only
absorbs the last digit of a JSON round trip."""
_UNCHECKED = frozenset({"decision_time", "agent", "requested"})
"""Shot fields not replayed: the clock, and two the replay takes from the record."""


@attrs.frozen
class Difference:
    """The first place where a replayed game leaves its record.

    Attributes:
        folder: the match folder of the game. game: its index (``meta.game``).
        shot: the 1-based shot number, or None for the game as a whole (its initial
            table, its end and winner, its forfeit).
        field: what differs (``pocketed``, ``winner``, ``action``, ``after`` ...).
        recorded, replayed: the two values.
    """

    folder: str
    game: int
    shot: int | None
    field: str
    recorded: Any
    replayed: Any

    def __str__(self) -> str:
        where = f"game {self.game}" + ("" if self.shot is None else f" shot {self.shot}")
        return (f"{self.folder}: {where}: {self.field}: recorded {_short(self.recorded)}, "
                f"replayed {_short(self.replayed)}")


@attrs.frozen
class Verdict:
    """What verifying a folder found.

    Attributes:
        folder: the folder verified. games: games replayed. shots: shots replayed.
        differences: the first difference of each game that has one.
    """

    folder: str
    games: int
    shots: int
    differences: tuple[Difference, ...]

    @property
    def ok(self) -> bool:
        return not self.differences

    def summary(self) -> str:
        if not self.games:
            return f"{self.folder}: no recorded games to replay"
        if self.ok:
            return (f"{self.folder}: {self.games} games, {self.shots} shots replayed; "
                    "every shot and result agrees with its record")
        return (f"{self.folder}: {len(self.differences)} of {self.games} games differ from their replay "
                f"({self.shots} shots replayed)")


def _short(v: Any) -> str:
    text = repr(v)
    return text if len(text) <= 120 else text[:117] + "..."


def _close(a: Any, b: Any) -> bool:
    """Equal, numbers within :data:`TOLERANCE` (lists and dicts element by element)."""
    if isinstance(a, bool) or isinstance(b, bool) or a is None or b is None or isinstance(a, str):
        return a == b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return math.isfinite(a) and math.isfinite(b) and abs(a - b) <= TOLERANCE
    if isinstance(a, Mapping) and isinstance(b, Mapping):
        return a.keys() == b.keys() and all(_close(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b))
    return a == b


def _shot_difference(recorded: ShotRecord, outcome: ShotOutcome) -> tuple[str, Any, Any] | None:
    """The first field in which a recorded shot differs from its replay."""
    want = recorded.to_dict()
    got = ShotRecord.from_outcome(outcome).to_dict()
    for key in [*got, *(k for k in want if k not in got)]:
        if key in _UNCHECKED or (key == "rest" and want.get(key) is None):  # rest: not kept by older records
            continue
        if not _close(want.get(key), got.get(key)):
            return key, want.get(key), got.get(key)
    return None


def _at_recorded_positions(state: TableState, layout: Mapping[str, tuple[float, float]]) -> TableState:
    """``state`` (the replayed turn, groups, counts) with the balls where the record
    left them (the record's ``after`` agreed with the replay within :data:`TOLERANCE`)."""
    xy = np.array(state.xy)
    for ball, pos in layout.items():
        xy[BALL_INDEX[ball]] = pos
    return state.with_balls(xy, state.pocketed)


def verify_game(record: GameRecord, settings: GameSettings, folder: str = "") -> tuple[Difference | None, int]:
    """Replay one recorded game under ``settings`` (its match's); returns its first
    difference (None if it agrees) and the number of shots replayed."""
    game = int(record.meta.get("game", -1))

    def diff(shot: int | None, field: str, recorded: Any, replayed: Any) -> tuple[Difference, int]:
        return Difference(folder, game, shot, field, recorded, replayed), n

    n = 0
    game_config = settings.game
    if record.meta.get("max_events", game_config.max_events) != game_config.max_events:
        return diff(None, "meta.max_events", record.meta["max_events"], game_config.max_events)
    env = eight_ball_v0.env(config=game_config)
    env.reset(seed=record.seed, options={"group": record.groups[SEATS[0]]})
    raw = env.unwrapped
    if record.noise != (raw.noise is not None):
        return diff(None, "noise", record.noise, raw.noise is not None)
    state = raw.table_state
    initial = {b: list(p) for b, p in state.to_layout().items()}
    if not _close({b: list(p) for b, p in record.initial.items()}, initial):
        return diff(None, "initial", record.initial, initial)
    if record.forfeit is not None and record.forfeit.shots_lost:
        return None, 0  # the shots died with the worker: nothing to replay
    last: ShotOutcome | None = None
    for k, shot in enumerate(record.shots, start=1):
        if last is not None and last.done:
            return diff(k, "end", "the game goes on", f"the game ended at shot {k - 1} ({last.end})")
        if shot.shooter != state.shooter:
            return diff(k, "shooter", shot.shooter, state.shooter)
        seeded = raw.noise is not None and shot.requested is not None
        try:
            last, _ = play_shot(state, shot.requested if seeded else shot.action, rules=raw.rules,
                                rng=raw.np_random, noise=raw.noise if seeded else None,
                                max_events=game_config.max_events, clip=False)
        except (ValueError, TypeError) as e:
            return diff(k, "requested" if seeded else "action", shot.to_dict()["requested" if seeded else "action"],
                        f"refused by the {raw.rules.name} rules ({e})")
        n += 1
        found = _shot_difference(shot, last)
        if found is not None:
            return diff(k, *found)
        state = _at_recorded_positions(last.next_state, shot.after)
    over = last is not None and last.done
    if record.forfeit is not None:
        if over:
            return diff(None, "forfeit", f"{record.forfeit.seat} forfeited at shot {record.forfeit.shot + 1}",
                        f"the game ended at shot {len(record.shots)} ({last.end})")
        if record.forfeit.shot != len(record.shots):
            return diff(None, "forfeit.shot", record.forfeit.shot, len(record.shots))
        return None, n
    if not over:
        return diff(None, "end", record.end, f"the game is not over after {len(record.shots)} shots")
    if record.end != str(last.end):
        return diff(None, "end", record.end, str(last.end))
    winner = None if last.winner is None else SEATS[last.winner]
    if record.winner != winner:
        return diff(None, "winner", record.winner, winner)
    return None, n


def _matches(folder: Path) -> Iterator[tuple[Path, MatchConfig]]:
    config = load_config(folder)
    if isinstance(config, LeagueConfig):
        for i, j in config.pairs():
            yield folder / config.pair_dir(i, j), config.match(i, j)
    else:
        yield folder, config


def verify_folder(folder: str | Path) -> Verdict:
    """Replay every recorded game of a match folder, or of each pair of a league folder.

    Raises:
        ValueError: a record that fails its schema check or is not a game of its match
            (one line naming the file and line), or a folder that is not a results folder.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"{folder}: not a folder")
    try:
        matches = list(_matches(folder))
    except FileNotFoundError as e:
        raise ValueError(str(e)) from None
    games = shots = 0
    differences = []
    for path, match in matches:
        for record in read_records(path, match):
            found, n = verify_game(record, match.settings, str(path))
            games += 1
            shots += n
            if found is not None:
                differences.append(found)
    return Verdict(str(folder), games, shots, tuple(differences))
