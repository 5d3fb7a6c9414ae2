"""Plain-text descriptions of a table and of a judged shot (``render_mode="ansi"``,
the ``play`` example, logs)."""

from __future__ import annotations

import attrs

from pool_marl.rules import Ruleset, ShotOutcome, get_ruleset
from pool_marl.table_state import SEATS, TableState


def describe_shot(o: ShotOutcome) -> str:
    """One line: who shot, the action played, what happened."""
    a = o.shot.action
    parts = [
        f"#{o.next_state.shot_count:>2} {SEATS[o.shooter]}",
        f"V0={a.V0:4.2f} phi={a.phi:6.2f} theta={a.theta:5.2f} a={a.a:+.3f} b={a.b:+.3f}",
        f"first={o.shot.first_contact or '-':>3}",
    ]
    placed = o.to_info().get("placed")  # the ruleset's key (ball in hand)
    if placed is not None:
        parts.append(f"cue placed ({placed[0]:.3f},{placed[1]:.3f})")
    if o.shot.action.pocket is not None:
        parts.append(f"8 called {o.shot.action.pocket}")
    if o.shot.pocketed:
        parts.append("pocketed " + ",".join(f"{b}@{p}" for b, p, _ in o.shot.pocketed))
    if o.fouls:
        parts.append("FOUL " + ",".join(o.fouls))
    if o.end is not None:
        who = "no result" if o.truncated else "draw" if o.winner is None else f"{SEATS[o.winner]} wins"
        parts.append(f"GAME OVER ({o.end}): {who}")
    elif o.keeps_turn:
        parts.append("shoots again")
    return "  ".join(parts)


def describe_table(state: TableState, last: ShotOutcome | None = None,
                   rules: str | Ruleset = "classroom") -> str:
    """A one-screen summary of the table (each seat's legal targets as ``rules`` says)
    and the last shot."""
    ruleset = get_ruleset(rules)
    allowed = ruleset.constraints(state)
    hand = "" if allowed.ball_in_hand is None else f", cue ball in hand ({allowed.ball_in_hand})"
    lines = [f"shot {state.shot_count}, {SEATS[state.shooter]} to {'break' if allowed.is_break else 'shoot'}{hand}"]
    for seat in (0, 1):
        g = state.groups[seat]
        targets = ruleset.legal_targets(attrs.evolve(state, shooter=seat))
        left = f"{len(state.remaining(g))} left, " if g is not None else ""
        lines.append(f"  {SEATS[seat]} ({g or 'open'}): {left}targets {','.join(targets) or '-'}")
    on = [b for b in state.balls_on_table()]
    lines.append("  on table: " + " ".join(f"{b}({x:.3f},{y:.3f})" for b, (x, y) in
                                           ((b, state.position(b)) for b in on)))
    if last is not None:
        lines.append("  last: " + describe_shot(last))
    return "\n".join(lines)
