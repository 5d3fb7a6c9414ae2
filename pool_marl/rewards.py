"""Per-shot reward tables: a small mapping from a judged :class:`ShotOutcome` to points.

The tables are the agents' (and the environment's opt-in shaped reward); they read the
judge's verdict and never re-derive a foul. Values from ``classroom-rules.md``.
"""

from __future__ import annotations

import attrs

from pool_marl.rules.core import EndReason, Foul, ShotOutcome
from pool_marl.table_state import CUE, EIGHT


@attrs.frozen
class RewardTable:
    """Points for one shot's outcome, added up as the course's agents do.

    Attributes:
        own_ball: each own-group ball pocketed.
        opponent_ball: each opponent ball pocketed.
        legal_eight: the 8 pocketed with the group cleared (and the cue not).
        illegal_eight: the 8 pocketed early (and the cue not).
        cue: the cue ball pocketed (the 8 not).
        cue_and_eight: both pocketed.
        first_contact_foul: no contact or a wrong first ball.
        no_rail_foul: contact, nothing pocketed, no cushion.
        legal_nothing: a clean shot that would otherwise score 0.
        sim_error: the simulation raised (the course's agents score that -500).
        other_foul: each foul the classroom rules do not have (standard rules: an
            illegal break, a ball off the table).

    The 8 is scored from the judge's verdict (``end``): legal, or any of the ways it
    loses; an 8 spotted on a standard break scores nothing.
    """

    own_ball: float = 50
    opponent_ball: float = -20
    legal_eight: float = 100
    illegal_eight: float = -150
    cue: float = -100
    cue_and_eight: float = -150
    first_contact_foul: float = -30
    no_rail_foul: float = -30
    legal_nothing: float = 10
    sim_error: float = -500
    other_foul: float = -30

    def score(self, o: ShotOutcome) -> float:
        if Foul.SIM_ERROR in o.fouls:
            return self.sim_error
        s = 0.0
        eight_lost = o.end in EIGHT_LOSSES
        if o.cue_pocketed and eight_lost:
            s += self.cue_and_eight
        elif o.cue_pocketed:
            s += self.cue
        elif o.end is EndReason.EIGHT_LEGAL:
            s += self.legal_eight
        elif eight_lost:
            s += self.illegal_eight
        others = sum(f in OTHER_FOULS for f in o.fouls)
        s += self.other_foul * others
        contact_foul = Foul.WRONG_FIRST_CONTACT in o.fouls or (
            Foul.NO_CONTACT in o.fouls and not _only_cue_and_eight(o)
        )
        if contact_foul:
            s += self.first_contact_foul
        if Foul.NO_RAIL in o.fouls:
            s += self.no_rail_foul
        s += self.own_ball * len(o.own_pocketed) + self.opponent_ball * len(o.opponent_pocketed)
        clean = not (o.cue_pocketed or eight_lost or o.end is EndReason.EIGHT_LEGAL or contact_foul
                     or Foul.NO_RAIL in o.fouls or others)
        if s == 0 and clean:
            s = self.legal_nothing
        return s


EIGHT_LOSSES = frozenset({EndReason.EIGHT_EARLY, EndReason.CUE_AND_EIGHT, EndReason.EIGHT_WRONG_POCKET,
                          EndReason.EIGHT_FOUL, EndReason.EIGHT_OFF_TABLE})
"""The ends that lose the game by the 8."""
OTHER_FOULS = frozenset({Foul.ILLEGAL_BREAK, Foul.BALL_OFF_TABLE})


def _only_cue_and_eight(o: ShotOutcome) -> bool:
    """The agents' exception: no contact is no contact foul when the shooter is on the 8
    and only the cue and the 8 are left (the judge still calls the foul). A no-contact
    shot is a foul, so ``next_state`` holds the table as it was before it."""
    return o.was_on_eight and set(o.next_state.balls_on_table()) <= {CUE, EIGHT}


BASIC = RewardTable()
"""BasicAgent's table."""
BASIC_PRO = RewardTable(legal_eight=150, illegal_eight=-500, cue_and_eight=-500)
"""BasicAgentPro's table."""
NEW_AGENT = RewardTable(illegal_eight=-200)
"""NewAgent's table: the seed paper's Table II (also the environment's shaped reward)."""
