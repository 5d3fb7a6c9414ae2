"""Per-shot reward tables: a small mapping from a judged :class:`ShotOutcome` to points.

The tables are the agents' (and the environment's opt-in shaped reward); they read the
judge's verdict and never re-derive a foul. Values from ``classroom-rules.md``.
"""

from __future__ import annotations

import attrs

from pool_marl.rules.core import Foul, ShotOutcome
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

    def score(self, o: ShotOutcome) -> float:
        if Foul.SIM_ERROR in o.fouls:
            return self.sim_error
        s = 0.0
        if o.cue_pocketed and o.eight_pocketed:
            s += self.cue_and_eight
        elif o.cue_pocketed:
            s += self.cue
        elif o.eight_pocketed:
            s += self.legal_eight if o.was_on_eight else self.illegal_eight
        contact_foul = Foul.WRONG_FIRST_CONTACT in o.fouls or (
            Foul.NO_CONTACT in o.fouls and not _only_cue_and_eight(o)
        )
        if contact_foul:
            s += self.first_contact_foul
        if Foul.NO_RAIL in o.fouls:
            s += self.no_rail_foul
        s += self.own_ball * len(o.own_pocketed) + self.opponent_ball * len(o.opponent_pocketed)
        clean = not (o.cue_pocketed or o.eight_pocketed or contact_foul or Foul.NO_RAIL in o.fouls)
        if s == 0 and clean:
            s = self.legal_nothing
        return s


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
