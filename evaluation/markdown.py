"""Markdown: a match's tables (:func:`match_tables`), and untrusted text (player labels,
specs, error messages) placed in them.

A label is whatever a user or a plug-in player called itself; in ``summary.md`` it must
stay text in any renderer: no raw HTML, no link, no broken table.
"""

from __future__ import annotations

import re
from typing import Any

_SPECIAL = re.compile(r"([\\`<>&\[\]|])")


def md_text(x: Any) -> str:
    """``x`` as inline Markdown text: one line, with the characters that could start
    HTML, an entity, a link, a code span or a table cell backslash-escaped."""
    return _SPECIAL.sub(r"\\\1", " ".join(str(x).split()))


def md_code(x: Any) -> str:
    """``x`` as an inline code span (HTML is never interpreted in one), its fence longer
    than any run of backticks inside."""
    s = " ".join(str(x).split())
    fence = "`" * (1 + max((len(r) for r in re.findall(r"`+", s)), default=0))
    pad = " " if s.startswith("`") or s.endswith("`") else ""
    return f"{fence}{pad}{s}{pad}{fence}"


def tally_cell(t: Any) -> str:
    """A :class:`~evaluation.stats.Tally` as ``"62.5% (5-0-3)"`` (W-D-L)."""
    if not t.games:
        return "-"
    return f"{100 * t.win_rate:.1f}% ({t.wins}-{t.draws}-{t.losses})"


def match_tables(stats: Any) -> str:
    """The tables of a :class:`~evaluation.stats.MatchStats` in Markdown."""
    a, b = stats.agents
    lines = [
        f"**{md_text(a.label)} vs {md_text(b.label)}**: {stats.games} games.",
        "",
        "| player | games | wins | draws | losses | score | win rate | 95% interval |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for s in stats.agents:
        o = s.overall
        lo, hi = o.interval
        lines.append(f"| {md_text(s.label)} | {o.games} | {o.wins} | {o.draws} | {o.losses} | {o.score:g} | "
                     f"{_pct(o.win_rate)} | {_pct(lo)} - {_pct(hi)} |")
    lines += ["", "Per seat and group, win rate (wins-draws-losses):", "",
              "| player | as breaker | as trailer | as solids | as stripes |", "|---|---|---|---|---|"]
    for s in stats.agents:
        lines.append(f"| {md_text(s.label)} | {tally_cell(s.as_breaker)} | {tally_cell(s.as_trailer)} | "
                     f"{tally_cell(s.as_solids)} | {tally_cell(s.as_stripes)} |")
    sp = stats.shots_per_game
    lines += ["", "How games ended:", "", "| end | games |", "|---|---|"]
    lines += [f"| {md_text(k)} | {v} |" for k, v in stats.ends.items()]
    if sp["n"]:
        lines += ["", f"Shots per game: mean {sp['mean']:.1f}, median {sp['median']:g}, "
                      f"min {sp['min']:g}, max {sp['max']:g}."]
    kinds = sorted(set(a.fouls) | set(b.fouls))
    lines += ["", "Fouls by kind (a shot may commit several):", "", "| player | shots | " + " | ".join([*map(md_text, kinds), "shots with a foul"]) + " |",
              "|---|---|" + "---|" * (len(kinds) + 1)]
    for s in stats.agents:
        rate = f"{100 * s.fouled_shots / s.shots:.0f}%" if s.shots else "-"
        cells = [md_text(s.label), str(s.shots), *(str(s.fouls.get(k, 0)) for k in kinds), rate]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "| player | decisions | median decision (s) | max decision (s) | decision time a game: "
              "median / 95th percentile / max (s) | forfeits |", "|---|---|---|---|---|---|"]
    for s in stats.agents:
        d = s.decision_time
        ff = ", ".join(f"{md_text(k)} {v}" for k, v in s.forfeits.items()) or "0"
        lines.append(f"| {md_text(s.label)} | {d['n']} | {_sec(d['median'])} | {_sec(d['max'])} | "
                     f"{game_time_cell(s.game_time)} | {ff} |")
    if stats.standard:
        lines += ["", "Standard rules: the break, the groups players ended with, ball in hand:", "",
                  "| player | breaks | legal breaks | balls pocketed a break | scratches on the break "
                  "| ended with | ball-in-hand turns converted |", "|---|---|---|---|---|---|---|"]
        for s in stats.standard:
            per = f"{s.break_pocketed / s.breaks:.2f}" if s.breaks else "-"
            ended = ", ".join(f"{md_text(k)} {v}" for k, v in s.groups.items())
            conv = (f"{_pct(s.in_hand_converted / s.in_hand_turns)} ({s.in_hand_converted}/{s.in_hand_turns})"
                    if s.in_hand_turns else "-")
            legal = f"{_pct(s.legal_breaks / s.breaks)} ({s.legal_breaks})" if s.breaks else "-"
            lines.append(f"| {md_text(s.label)} | {s.breaks} | {legal} | {per} | {s.break_scratches} | {ended} | {conv} |")
    reasons = [(s.label, r) for s in stats.agents for r in s.forfeit_reasons]
    if reasons:
        lines += ["", "Forfeit reasons:", ""] + [f"- {md_text(lab)}: {md_text(r)}" for lab, r in reasons]
    return "\n".join(lines) + "\n"


def _sec(x: float | None) -> str:
    return "-" if x is None else f"{x:.3g}"


def game_time_cell(g: dict[str, Any]) -> str:
    """``median / p95 / max`` of a :attr:`~evaluation.stats.AgentStats.game_time` (older summaries lack it)."""
    return " / ".join(_sec(g.get(k)) for k in ("median", "p95", "max")) if g else "-"


def _pct(x: float) -> str:
    return "-" if x != x else f"{100 * x:.1f}%"
