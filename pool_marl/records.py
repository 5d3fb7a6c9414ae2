"""The record of a played game: one typed record, read back with ``from_dict``.

A :class:`GameRecord` is one JSON line of a match's records (``games.jsonl``): seeds,
seats, groups, the initial table and every shot as a :class:`ShotRecord` (the judged
outcome, the action asked for and the one played, the table after it, the decision
time). It is enough to replay any game deterministically (:mod:`pool_marl.replay`) or to
recompute every statistic. ``to_dict`` writes the JSON form with its
``schema_version``; ``from_dict`` is the record's schema check: it reads the JSON back
(a record without ``schema_version`` is version 1, the form every record had before the
field) and raises ``ValueError`` naming the field of a malformed or impossible record
(a count that is not an integer, a winner that is not a seat, a forfeit whose winner is
the forfeiting seat ...).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from typing import Any

import attrs
import numpy as np

from pool_marl.action import FIELDS, Action
from pool_marl.rules import RULESETS
from pool_marl.rules.core import EndReason, ShotOutcome
from pool_marl.table_state import SEATS, TableState

SCHEMA_VERSION = 1
"""The version of the record formats this code writes and reads."""
OLD_FORM = "a form written by an older pool_marl: `pool-arena migrate DIR` rewrites it in the current one"
GROUPS = ("solid", "stripe")
FORFEIT_KINDS = ("error", "timeout", "invalid_action", "crash")

Layout = dict[str, tuple[float, float]]
"""Ball id -> (x, y) in metres, the balls on the table."""

_MISSING = object()


def _field(d: Mapping[str, Any], key: str, where: str, conv: Any = None, default: Any = _MISSING) -> Any:
    """``conv(d[key])`` (``default`` if absent and given; null only where the default
    is None), or a ``ValueError`` naming ``where.key``."""
    if key not in d:
        if default is _MISSING:
            raise ValueError(f"{where}: missing field {key!r}")
        return default
    v = d[key]
    if conv is None or (v is None and default is None):
        return v
    try:
        return conv(v)
    except (TypeError, ValueError, KeyError, IndexError) as e:
        msg = str(e)
        raise ValueError(msg if msg.startswith(f"{where}.") else f"{where}.{key}: {msg}") from None


def check_schema_version(d: Mapping[str, Any], where: str) -> None:
    """``ValueError`` unless ``d`` is of :data:`SCHEMA_VERSION` (absent: version 1)."""
    v = d.get("schema_version", 1)
    if isinstance(v, bool) or v != SCHEMA_VERSION:
        raise ValueError(f"{where}: schema_version {v!r}; this pool_marl reads version {SCHEMA_VERSION} "
                         "(a newer pool_marl wrote it)")


def _short(v: Any) -> str:
    text = repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


def _int(v: Any) -> int:
    """An integer (not a bool, not a float such as ``1e400``)."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Integral):
        raise ValueError(f"expected an integer, got {_short(v)}")
    return int(v)


def _count(v: Any) -> int:
    v = _int(v)
    if not 0 <= v < 2**31:
        raise ValueError(f"expected a count in [0, 2**31), got {_short(v)}")
    return v


def _seed(v: Any) -> int:
    v = _int(v)
    if not 0 <= v < 2**64:
        raise ValueError(f"expected a seed in [0, 2**64), got {_short(v)}")
    return v


def _bool(v: Any) -> bool:
    if not isinstance(v, (bool, np.bool_)):
        raise ValueError(f"expected true or false, got {_short(v)}")
    return bool(v)


def _float(v: Any) -> float:
    """A finite number."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real) or not math.isfinite(v):
        raise ValueError(f"expected a finite number, got {_short(v)}")
    return float(v)


def _seconds(v: Any) -> float:
    v = _float(v)
    if v < 0:
        raise ValueError(f"expected seconds >= 0, got {v!r}")
    return v


def _str(v: Any) -> str:
    if not isinstance(v, str):
        raise ValueError(f"expected a string, got {_short(v)}")
    return v


def _one_of(allowed: tuple[Any, ...]) -> Any:
    def conv(v: Any) -> Any:
        if isinstance(v, bool) or v not in allowed:
            raise ValueError(f"expected one of {list(allowed)}, got {_short(v)}")
        return v
    return conv


def _list(v: Any) -> list[Any]:
    if not isinstance(v, list):
        raise ValueError(f"expected a list, got {_short(v)}")
    return v


def _strs(v: Any) -> tuple[str, ...]:
    return tuple(_str(x) for x in _list(v))


def _per_seat(conv: Any) -> Any:
    """A ``{player_0: ..., player_1: ...}`` object with ``conv`` applied to each value."""
    def per_seat(v: Any) -> dict[str, Any]:
        v = _mapping(v)
        if sorted(v) != list(SEATS):
            raise ValueError(f"expected the seats {list(SEATS)} as keys, got {_short(sorted(v))}")
        return {seat: conv(v[seat]) for seat in SEATS}
    return per_seat


def _pocketed(v: Any) -> tuple[tuple[str, str], ...]:
    out = []
    for x in _list(v):
        if not isinstance(x, list) or len(x) != 2:
            raise ValueError(f"expected [ball, pocket] pairs, got {_short(x)}")
        out.append((_str(x[0]), _str(x[1])))
    return tuple(out)


def _groups(v: Any) -> list[str | None]:
    """Each seat's group after a shot (standard rules; None while the table is open)."""
    v = _list(v)
    if len(v) != 2:
        raise ValueError(f"expected one group a seat, got {_short(v)}")
    return [_one_of((None, *GROUPS))(g) for g in v]


def _point(v: Any) -> tuple[float, float]:
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise ValueError(f"expected [x, y], got {_short(v)}")
    return (_float(v[0]), _float(v[1]))


def _extra(d: dict[str, Any], where: str) -> dict[str, Any]:
    """A ruleset's extra keys, kept as they are; the ones :class:`ShotRecord`'s typed
    properties read are checked."""
    _field(d, "groups", where, _groups, None)
    _field(d, "placed", where, _point, None)
    _field(d, "called", where, _str, None)
    for key in ("break", "placement_moved", "truncated"):
        _field(d, key, where, _bool, None)
    return d


def _mapping(v: Any) -> dict[str, Any]:
    if not isinstance(v, Mapping):
        raise ValueError(f"expected an object, got {type(v).__name__}")
    return dict(v)


def _layout(v: Any) -> Layout:
    if not isinstance(v, Mapping):
        raise ValueError(f"expected {{ball: [x, y]}}, got {type(v).__name__}")
    out = {}
    for b, p in v.items():
        if not isinstance(p, (list, tuple)) or len(p) != 2:
            raise ValueError(f"ball {b!r}: expected [x, y], got {_short(p)}")
        try:
            out[str(b)] = (_float(p[0]), _float(p[1]))
        except ValueError as e:
            raise ValueError(f"ball {b!r}: {e}") from None
    return out


def _layout_json(layout: Mapping[str, tuple[float, float]]) -> dict[str, list[float]]:
    return {b: [float(x), float(y)] for b, (x, y) in layout.items()}


def _action(v: Any) -> Action:
    """An action from its record form: ``{field: value}`` (with ``cue`` / ``pocket``
    when set) or a list of five."""
    try:
        if isinstance(v, Mapping):
            cue = v.get("cue")
            return Action(**{f: float(v[f]) for f in FIELDS},
                          cue=None if cue is None else (float(cue[0]), float(cue[1])),
                          pocket=None if v.get("pocket") is None else str(v["pocket"]))
        vals = [float(x) for x in v]
        if len(vals) != len(FIELDS):
            raise ValueError(f"{len(vals)} values")
        return Action(*vals)
    except (TypeError, ValueError, KeyError, IndexError) as e:
        raise ValueError(f"expected an action {FIELDS} ({e})") from None


@attrs.frozen
class ShotRecord:
    """One played shot: ``ShotOutcome.to_info()`` plus what the game adds.

    Attributes:
        agent: the shooter's seat name (``player_0`` / ``player_1``).
        shooter: the shooter's seat index.
        action: the action played (after noise and clipping).
        requested: the action asked for, as the ruleset accepted it (before noise);
            None in records that did not keep it. On disk its five numbers (the
            placement and call are the played action's).
        first_contact, pocketed, own_pocketed, opponent_pocketed, cushion_balls, fouls,
            keeps_turn, end, winner, shot_count, n_events, capped, error: the judged
            outcome (see :meth:`ShotOutcome.to_info`); ``pocketed`` as (ball, pocket).
        decision_time: seconds the player took to decide (None outside a game).
        after: the table once the shot is judged (restored on a foul).
        rest: where the balls physically stopped (a replay checks it).
        extra: keys a ruleset's ``to_info`` adds beyond these, kept as they are.
    """

    agent: str
    shooter: int
    action: Action
    requested: Action | None
    first_contact: str | None
    pocketed: tuple[tuple[str, str], ...]
    own_pocketed: tuple[str, ...]
    opponent_pocketed: tuple[str, ...]
    cushion_balls: tuple[str, ...]
    fouls: tuple[str, ...]
    keeps_turn: bool
    end: str | None
    winner: int | None
    shot_count: int
    n_events: int
    capped: bool
    error: str | None
    decision_time: float | None
    after: Layout
    rest: Layout | None
    extra: dict[str, Any] = attrs.field(factory=dict)

    @classmethod
    def from_outcome(cls, outcome: ShotOutcome, decision_time: float | None = None) -> ShotRecord:
        """The record of a judged shot."""
        d = outcome.to_info()
        d.update(agent=SEATS[outcome.shooter], decision_time=decision_time,
                 after=_layout_json(outcome.next_state.to_layout()),
                 rest=_layout_json(outcome.shot.final.to_layout()))
        return cls.from_dict(d)

    @property
    def was_break(self) -> bool | None:
        """The shot was the opening break; None when its ruleset does not say (the
        classroom rules: the break is no shot of its own kind there)."""
        return self.extra.get("break")

    @property
    def placed(self) -> tuple[float, float] | None:
        """Where the cue ball was placed under ball in hand, or None."""
        v = self.extra.get("placed")
        return None if v is None else _point(v)

    @property
    def called(self) -> str | None:
        """The pocket called for the shot, or None."""
        return self.extra.get("called")

    @property
    def groups_after(self) -> tuple[str | None, str | None] | None:
        """Each seat's group after the shot (None while the table is open) when its
        ruleset decides groups at the table; None when they are fixed at the start."""
        v = self.extra.get("groups")
        return None if v is None else (v[0], v[1])

    @property
    def before_noise(self) -> Action:
        """The requested action if recorded, else the played one."""
        return self.requested if self.requested is not None else self.action

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (``requested`` as a list of five, as records always held it)."""
        return {
            "shooter": self.shooter,
            "action": self.action.to_dict(),
            "first_contact": self.first_contact,
            "pocketed": [[b, p] for b, p in self.pocketed],
            "own_pocketed": list(self.own_pocketed),
            "opponent_pocketed": list(self.opponent_pocketed),
            "cushion_balls": list(self.cushion_balls),
            "fouls": list(self.fouls),
            "keeps_turn": self.keeps_turn,
            "end": self.end,
            "winner": self.winner,
            "shot_count": self.shot_count,
            "n_events": self.n_events,
            "capped": self.capped,
            "error": self.error,
            **self.extra,
            "agent": self.agent,
            "requested": None if self.requested is None else [float(v) for v in self.requested.to_array()],
            "decision_time": self.decision_time,
            "after": _layout_json(self.after),
            "rest": None if self.rest is None else _layout_json(self.rest),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], where: str = "shot") -> ShotRecord:
        """A shot from its JSON form; ``ValueError`` naming the field if malformed."""
        d = _mapping_or_raise(d, where)
        seat = _one_of((0, 1))
        if "shooter" not in d and "agent" in d:
            raise ValueError(f"{where}: no 'shooter', only 'agent' ({OLD_FORM})")
        shooter = _field(d, "shooter", where, seat)
        agent = _field(d, "agent", where, _one_of(SEATS), SEATS[shooter])
        if agent != SEATS[shooter]:
            raise ValueError(f"{where}: agent {agent!r} is not the shooter's seat {SEATS[shooter]!r}")
        opt = {"default": None}
        action = _field(d, "action", where, _action)
        return cls(
            agent=agent,
            shooter=shooter,
            action=action,
            requested=_field(d, "requested", where, lambda v: action.with_strike(_action(v).to_array()), **opt),
            first_contact=_field(d, "first_contact", where, _str, **opt),
            pocketed=_field(d, "pocketed", where, _pocketed, ()),
            own_pocketed=_field(d, "own_pocketed", where, _strs, ()),
            opponent_pocketed=_field(d, "opponent_pocketed", where, _strs, ()),
            cushion_balls=_field(d, "cushion_balls", where, _strs, ()),
            fouls=_field(d, "fouls", where, _strs, ()),
            keeps_turn=_field(d, "keeps_turn", where, _bool, False),
            end=_field(d, "end", where, _one_of(tuple(EndReason)), **opt),
            winner=_field(d, "winner", where, seat, **opt),
            shot_count=_field(d, "shot_count", where, _count, 0),
            n_events=_field(d, "n_events", where, _count, 0),
            capped=_field(d, "capped", where, _bool, False),
            error=_field(d, "error", where, _str, **opt),
            decision_time=_field(d, "decision_time", where, _seconds, **opt),
            after=_field(d, "after", where, _layout),
            rest=_field(d, "rest", where, _layout, **opt),
            extra=_extra({k: v for k, v in d.items() if k not in _SHOT_KEYS}, where),
        )


_SHOT_KEYS = frozenset(f.name for f in attrs.fields(ShotRecord)) - {"extra"}


@attrs.frozen
class Forfeit:
    """Why a game ended by forfeit.

    Attributes:
        seat: the seat that forfeited. reason: the error or time-out message.
        kind: ``error`` (``reset``/``act`` raised, ``SystemExit`` included),
            ``timeout`` (over the decision time limit), ``invalid_action`` (the
            environment refused the action, e.g. NaN) or ``crash`` (the worker process
            ended during the game: ``os._exit``, a native crash, a kill).
        shot: the index of the shot the seat failed to play.
        shots_lost: the game's shots were lost with its worker (``shots`` is empty).
    """

    seat: str
    reason: str
    kind: str
    shot: int
    shots_lost: bool = False

    def to_dict(self) -> dict[str, Any]:
        d = attrs.asdict(self)
        if not self.shots_lost:
            del d["shots_lost"]
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], where: str = "forfeit") -> Forfeit:
        d = _mapping_or_raise(d, where)
        return cls(_field(d, "seat", where, _one_of(SEATS)), _field(d, "reason", where, _str),
                   _field(d, "kind", where, _one_of(FORFEIT_KINDS)), _field(d, "shot", where, _count),
                   _field(d, "shots_lost", where, _bool, False))


@attrs.define
class GameRecord:
    """One game, as played.

    Attributes:
        seed: the game seed (the environment's reset seed; players' seeds derive from it).
        players: seat (``player_0`` breaks) -> player label.
        groups: seat -> ``"solid"`` / ``"stripe"``.
        rules: ruleset name. noise: whether execution noise was on.
        initial: the table at the start (the rack or layout).
        shots: every shot played, in order.
        winner: the winning seat, or None (a draw, or the game is not over).
        end: the :class:`EndReason` value (``eight_legal``, ``shot_limit``, ``forfeit`` ...).
        forfeit: who forfeited and why, else None.
        meta: free-form extras. A match's records hold ``game`` (the index in the
            match), ``match_seed``, ``agents`` (the two labels in match order),
            ``breaker_agent`` (which of them sits in ``player_0``), ``max_events`` (the
            event cap, which a replay must use) and ``timing`` (``wall_s``, ``cpu_s``,
            ``pid`` of the worker; differs between runs).
    """

    seed: int
    players: dict[str, str]
    groups: dict[str, str]
    rules: str
    noise: bool
    initial: Layout
    shots: list[ShotRecord] = attrs.field(factory=list)
    winner: str | None = None
    end: str | None = None
    forfeit: Forfeit | None = None
    meta: dict[str, Any] = attrs.field(factory=dict)

    @classmethod
    def start(cls, seed: int, players: tuple[str, str], groups: tuple[str, str], rules: str,
              noise: bool, state: TableState, meta: Mapping[str, Any] | None = None) -> GameRecord:
        """The record of a game about to start from ``state``."""
        return cls(seed=int(seed), players=dict(zip(SEATS, players)), groups=dict(zip(SEATS, groups)),
                   rules=rules, noise=bool(noise), initial=dict(state.to_layout()), meta=dict(meta or {}))

    def add_shot(self, outcome: ShotOutcome, decision_time: float | None = None) -> ShotRecord:
        """Append a judged shot (and the result, if it ended the game)."""
        shot = ShotRecord.from_outcome(outcome, decision_time)
        self.shots.append(shot)
        if outcome.done:
            self.winner = None if outcome.winner is None else SEATS[outcome.winner]
            self.end = str(outcome.end)
        return shot

    def set_forfeit(self, seat: int, kind: str, reason: str, *, shot: int | None = None,
                    shots_lost: bool = False) -> None:
        """End the game as a forfeit by ``seat`` (0/1) at ``shot`` (default: the next
        shot): the other seat wins."""
        self.forfeit = Forfeit(SEATS[seat], reason, kind, len(self.shots) if shot is None else int(shot),
                               shots_lost)
        self.winner = SEATS[1 - seat]
        self.end = str(EndReason.FORFEIT)

    @property
    def index(self) -> int | None:
        """The game's index in its match (``meta["game"]``), None for a single game."""
        return self.meta.get("game")

    def seat_of(self, label: str) -> str:
        """The seat the player labelled ``label`` played in (``KeyError`` if neither)."""
        for seat in SEATS:
            if self.players[seat] == label:
                return seat
        raise KeyError(f"{label!r} did not play game {self.index}")

    def score(self, seat: str) -> float:
        """1, 0.5 or 0 for the player in ``seat`` (a game without a winner is a draw)."""
        if self.winner is None:
            return 0.5
        return 1.0 if self.winner == seat else 0.0

    def final_group(self, seat: str) -> str | None:
        """The group ``seat`` owned: fixed at the start (classroom) or, when the shots
        say (standard rules), the one it had after the last shot (None: the table
        stayed open)."""
        for shot in reversed(self.shots):
            if shot.groups_after is not None:
                return shot.groups_after[SEATS.index(seat)]
        if self.rules == "standard":
            return None
        return self.groups[seat]

    def to_dict(self) -> dict[str, Any]:
        return {
            "schema_version": SCHEMA_VERSION,
            "seed": self.seed,
            "players": dict(self.players),
            "groups": dict(self.groups),
            "rules": self.rules,
            "noise": self.noise,
            "initial": _layout_json(self.initial),
            "shots": [s.to_dict() for s in self.shots],
            "winner": self.winner,
            "end": self.end,
            "forfeit": None if self.forfeit is None else self.forfeit.to_dict(),
            "meta": dict(self.meta),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> GameRecord:
        """A record from its JSON form: its schema check. ``ValueError`` naming the
        field of a malformed record, or of an impossible one (a forfeit won by the seat
        that forfeited, a winner without an end, both seats with one group)."""
        if isinstance(d, GameRecord):
            return d
        where = "record"
        d = _mapping_or_raise(d, where)
        check_schema_version(d, where)

        def shots(v: Any) -> list[ShotRecord]:
            return [ShotRecord.from_dict(s, f"{where}.shots[{k}]") for k, s in enumerate(_list(v))]

        r = cls(
            seed=_field(d, "seed", where, _seed),
            players=_field(d, "players", where, _per_seat(_str)),
            groups=_field(d, "groups", where, _per_seat(_one_of(GROUPS))),
            rules=_field(d, "rules", where, _one_of(tuple(RULESETS))),
            noise=_field(d, "noise", where, _bool),
            initial=_field(d, "initial", where, _layout),
            shots=_field(d, "shots", where, shots, []),
            winner=_field(d, "winner", where, _one_of(SEATS), None),
            end=_field(d, "end", where, _one_of(tuple(EndReason)), None),
            forfeit=_field(d, "forfeit", where, lambda v: Forfeit.from_dict(v, f"{where}.forfeit"), None),
            meta=_field(d, "meta", where, _mapping, {}) or {},
        )
        if r.groups["player_0"] == r.groups["player_1"]:
            raise ValueError(f"{where}.groups: both seats own {r.groups['player_0']!r}")
        if r.winner is not None and r.end is None:
            raise ValueError(f"{where}: winner {r.winner!r} without an end")
        if (r.forfeit is not None) != (r.end == EndReason.FORFEIT):
            raise ValueError(f"{where}: end {r.end!r} {'with' if r.forfeit else 'without'} a forfeit")
        if r.forfeit is not None and r.winner != SEATS[1 - SEATS.index(r.forfeit.seat)]:
            raise ValueError(f"{where}: {r.forfeit.seat} forfeited, so the winner is the other seat, not {r.winner!r}")
        return r


def upgrade_record(d: Any) -> Any:
    """A game record's JSON in the current form: shots that named only their ``agent``
    (records older than :data:`SCHEMA_VERSION` 1) get their ``shooter``. Anything it
    does not recognise is left as it is, for :meth:`GameRecord.from_dict` to judge."""
    if not isinstance(d, dict) or not isinstance(d.get("shots"), list):
        return d
    shots = [{**s, "shooter": SEATS.index(s["agent"])}
             if isinstance(s, dict) and "shooter" not in s and s.get("agent") in SEATS else s for s in d["shots"]]
    return {**d, "shots": shots}


def _mapping_or_raise(d: Any, where: str) -> Mapping[str, Any]:
    try:
        return _mapping(d)
    except ValueError as e:
        raise ValueError(f"{where}: {e}") from None
