"""Match statistics from game records: what the course's single win rate hides.
(Their tables in Markdown: :func:`evaluation.markdown.match_tables`.)

Score: a win is 1, a draw 0.5, a loss 0; win rate = score / games, with a Wilson 95 %
interval (draws enter as half a success). Per agent: the same split by seat (breaker /
trailer) and by group (solids / stripes), shots taken, fouls by kind, forfeits, and
decision time (median, max). Per match: how games ended and shots per game.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Sequence
from typing import Any

import attrs
import numpy as np

from pool_marl.records import GameRecord
from pool_marl.table_state import SEATS

Z95 = 1.959963984540054


def wilson(score: float, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval for a rate of ``score`` successes in ``n`` trials."""
    if n <= 0:
        return (0.0, 1.0)
    p = score / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, centre - half), min(1.0, centre + half))


@attrs.frozen
class Tally:
    """Wins, draws and losses of one agent over a set of games.

    Attributes:
        games, wins, draws, losses: counts (``wins + draws + losses == games``).
    """

    games: int = 0
    wins: int = 0
    draws: int = 0
    losses: int = 0

    @property
    def score(self) -> float:
        return self.wins + 0.5 * self.draws

    @property
    def win_rate(self) -> float:
        return self.score / self.games if self.games else float("nan")

    @property
    def interval(self) -> tuple[float, float]:
        return wilson(self.score, self.games)

    def add(self, result: float) -> Tally:
        return Tally(
            self.games + 1,
            self.wins + (result == 1.0),
            self.draws + (result == 0.5),
            self.losses + (result == 0.0),
        )

    def to_dict(self) -> dict[str, Any]:
        lo, hi = self.interval
        return {**attrs.asdict(self), "score": self.score, "win_rate": _num(self.win_rate), "ci95": [lo, hi]}


def _num(x: float) -> float | None:
    return None if x != x else float(x)


def _summary(values: Sequence[float]) -> dict[str, float | int | None]:
    if not values:
        return {"n": 0, "mean": None, "median": None, "min": None, "max": None}
    a = np.asarray(values, dtype=float)
    return {"n": int(a.size), "mean": float(a.mean()), "median": float(np.median(a)),
            "min": float(a.min()), "max": float(a.max())}


def _per_game(values: Sequence[float]) -> dict[str, float | int | None]:
    """:func:`_summary` plus the 95th percentile (numpy's linear reading)."""
    return dict(_summary(values), p95=float(np.percentile(values, 95)) if len(values) else None)


@attrs.frozen
class AgentStats:
    """One agent's results in a match.

    Attributes:
        label: the agent's name in the records.
        overall: all its games.
        as_breaker, as_trailer: split by seat (``player_0`` breaks).
        as_solids, as_stripes: split by the group it owned (standard rules: ended
            the game with; a game left open counts in neither).
        shots: shots it played.
        fouled_shots: its shots with at least one foul.
        fouls: foul kind -> count, over its shots (a shot may commit several).
        forfeits: forfeit kind (``error``, ``timeout``, ``invalid_action``) -> games.
        forfeit_reasons: the distinct reasons, as recorded.
        decision_time: ``{n, mean, median, min, max}`` seconds per decision.
        game_time: ``{n, mean, median, min, max, p95}`` of its decision seconds summed
            over each game (the issue's time budget is per player per game).
    """

    label: str
    overall: Tally
    as_breaker: Tally
    as_trailer: Tally
    as_solids: Tally
    as_stripes: Tally
    shots: int
    fouled_shots: int
    fouls: dict[str, int]
    forfeits: dict[str, int]
    forfeit_reasons: list[str]
    decision_time: dict[str, Any]
    game_time: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        d = {"label": self.label, "shots": self.shots, "fouled_shots": self.fouled_shots, "fouls": dict(self.fouls),
             "forfeits": dict(self.forfeits), "forfeit_reasons": list(self.forfeit_reasons),
             "decision_time": dict(self.decision_time), "game_time": dict(self.game_time)}
        for name in ("overall", "as_breaker", "as_trailer", "as_solids", "as_stripes"):
            d[name] = getattr(self, name).to_dict()
        return d


def agent_stats(records: Iterable[GameRecord], label: str) -> AgentStats:
    """Statistics of the agent named ``label`` over the records it played in."""
    t = {k: Tally() for k in ("overall", "as_breaker", "as_trailer", "as_solids", "as_stripes")}
    shots = fouled = 0
    fouls: Counter[str] = Counter()
    forfeits: Counter[str] = Counter()
    reasons: list[str] = []
    times: list[float] = []
    per_game: list[float] = []
    for r in records:
        seat = r.seat_of(label)
        res = r.score(seat)
        t["overall"] = t["overall"].add(res)
        k = "as_breaker" if seat == SEATS[0] else "as_trailer"
        t[k] = t[k].add(res)
        g = r.final_group(seat)
        if g is not None:  # a standard game can end on an open table
            k = "as_solids" if g == "solid" else "as_stripes"
            t[k] = t[k].add(res)
        spent = 0.0
        for s in r.shots:
            if s.agent == seat:
                shots += 1
                fouled += bool(s.fouls)
                fouls.update(s.fouls)
                if s.decision_time is not None:
                    times.append(s.decision_time)
                    spent += s.decision_time
        per_game.append(spent)
        f = r.forfeit
        if f is not None and f.seat == seat:
            forfeits[f.kind] += 1
            if f.reason not in reasons:
                reasons.append(f.reason)
    return AgentStats(label=label, shots=shots, fouled_shots=fouled, fouls=dict(sorted(fouls.items())),
                      forfeits=dict(sorted(forfeits.items())), forfeit_reasons=reasons,
                      decision_time=_summary(times), game_time=_per_game(per_game), **t)


@attrs.frozen
class StandardStats:
    """What only standard 8-ball has, for one agent (from the shots' infos).

    Attributes:
        label: the agent.
        breaks: breaks it played; legal_breaks: those that were legal.
        break_pocketed: object balls its breaks pocketed (the 8 included).
        break_scratches: its breaks that pocketed the cue ball.
        groups: group it ended the game with (``solid``, ``stripe``, ``open``) -> games.
        in_hand_turns: shots it played with ball in hand (breaks not counted);
            in_hand_converted: of those, the ones that kept the table or won the game.
    """

    label: str
    breaks: int = 0
    legal_breaks: int = 0
    break_pocketed: int = 0
    break_scratches: int = 0
    groups: dict[str, int] = attrs.field(factory=dict)
    in_hand_turns: int = 0
    in_hand_converted: int = 0

    def to_dict(self) -> dict[str, Any]:
        return attrs.asdict(self)


def standard_stats(records: Iterable[GameRecord], label: str) -> StandardStats:
    """:class:`StandardStats` of ``label`` over records of standard games (shots whose
    ruleset says whether they broke: :attr:`ShotRecord.was_break`); games without shots
    count as ``open``."""
    n = Counter()
    groups: Counter[str] = Counter()
    for r in records:
        seat = r.seat_of(label)
        groups[r.final_group(seat) or "open"] += 1
        for s in r.shots:
            if s.agent != seat or s.was_break is None:
                continue
            if s.was_break:
                n["breaks"] += 1
                n["legal_breaks"] += "illegal_break" not in s.fouls
                n["break_pocketed"] += sum(b != "cue" for b, _ in s.pocketed)
                n["break_scratches"] += any(b == "cue" for b, _ in s.pocketed)
            elif s.placed is not None:
                n["in_hand_turns"] += 1
                n["in_hand_converted"] += bool(s.keeps_turn or s.winner == s.shooter)
    return StandardStats(label, groups=dict(sorted(groups.items())), **n)


@attrs.frozen
class MatchStats:
    """Everything :mod:`evaluation.stats` computes for a match between two agents.

    Attributes:
        agents: the two agents' statistics, in match order.
        games: games played.
        ends: end reason (``eight_legal``, ``eight_early``, ``cue_and_eight``,
            ``shot_limit``, ``forfeit``) -> games.
        shots_per_game: ``{n, mean, median, min, max}``.
        curve: agent 0's running win rate after each game (in game-index order), as
            ``(games, win_rate, lo, hi)`` rows.
        standard: each agent's :class:`StandardStats` when the games were played
            under standard rules, else None.
    """

    agents: tuple[AgentStats, AgentStats]
    games: int
    ends: dict[str, int]
    shots_per_game: dict[str, Any]
    curve: list[tuple[int, float, float, float]]
    standard: tuple[StandardStats, StandardStats] | None = None

    @classmethod
    def from_records(cls, records: Sequence[GameRecord], labels: tuple[str, str]) -> MatchStats:
        records = sorted(records, key=lambda r: r.index or 0)
        curve, score = [], 0.0
        for n, r in enumerate(records, 1):
            score += r.score(r.seat_of(labels[0]))
            curve.append((n, score / n, *wilson(score, n)))
        return cls(
            agents=(agent_stats(records, labels[0]), agent_stats(records, labels[1])),
            games=len(records),
            ends=dict(sorted(Counter(str(r.end) for r in records).items())),
            shots_per_game=_summary([len(r.shots) for r in records]),
            curve=curve,
            standard=tuple(standard_stats(records, lab) for lab in labels)  # type: ignore[arg-type]
            if any(r.rules == "standard" for r in records) else None,
        )

    def to_dict(self) -> dict[str, Any]:
        return {"games": self.games, "agents": [a.to_dict() for a in self.agents],
                "ends": dict(self.ends), "shots_per_game": dict(self.shots_per_game),
                "curve": [list(c) for c in self.curve],
                **({"standard": [s.to_dict() for s in self.standard]} if self.standard else {})}
