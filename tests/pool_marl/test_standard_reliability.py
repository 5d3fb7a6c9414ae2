"""Random-action standard games (noise on, full racks): every game ends (a win, a loss or
a truncation), no ball is ever left off the table, no placement ever stalls a game.

pooltool can let a ball through a cushion (a masse pinning it against the rail:
``test_a_masse_can_drive_the_cue_ball_through_a_cushion``); the judge's ``ball_off_table``
foul then puts it back (the cue ball in hand, an object ball spotted), so such shots are
counted, not refused.

The 1,000 games (``uv run pytest tests/pool_marl/test_standard_reliability.py -m slow -s``),
run once: passed in 45 min 37 s on the shared 2-core machine (load about 10; 7 min of
CPU): 980 won, 20 truncated at 200 shots, no draw, 2 shots with a ball through a cushion."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from pool_marl import eight_ball_v0
from pool_marl.observation import XY_HIGH, XY_LOW


def play_random_games(n: int, seed: int = 0) -> Counter:
    env = eight_ball_v0.env(rules="standard")
    space = env.action_space("player_0")
    ends: Counter = Counter()
    for g in range(n):
        env.reset(seed=seed + g)
        rng = np.random.default_rng(seed + g)
        steps = 0
        for agent in env.agent_iter(max_iter=2 * env.unwrapped.rules.max_shots + 4):
            _, _, term, trunc, _ = env.last()
            if term or trunc:
                env.step(None)
                continue
            env.step({"shot": rng.uniform(space["shot"].low, space["shot"].high),
                      "cue": rng.uniform(space["cue"].low, space["cue"].high) * rng.uniform(0.0, 1.5),
                      "pocket": int(rng.integers(6))})
            steps += 1
            s = env.unwrapped.table_state
            on = ~s.pocketed
            assert np.all((s.xy[on] >= XY_LOW) & (s.xy[on] <= XY_HIGH)), f"game {g}: a ball off the table"
            if "ball_off_table" in env.infos[agent]["shot"]["fouls"]:
                ends["shots with a ball through a cushion"] += 1
                assert s.ball_in_hand is not None or env.unwrapped.last_outcome.done, f"game {g}"
        raw = env.unwrapped
        assert not raw.agents or all(raw.terminations.values()) or all(raw.truncations.values()), f"game {g}"
        o = raw.last_outcome
        assert o.done and steps == o.next_state.shot_count <= raw.rules.max_shots
        ends["truncated" if o.truncated else "won" if o.winner is not None else "draw"] += 1
    return ends


def games(ends: Counter) -> int:
    return ends["won"] + ends["truncated"] + ends["draw"]


def test_a_few_random_standard_games_end():
    ends = play_random_games(3)
    assert games(ends) == 3 and ends["draw"] == 0


@pytest.mark.slow
def test_a_thousand_random_standard_games_end():
    ends = play_random_games(1000)
    print(f"1,000 random standard games: {dict(ends)}")
    assert games(ends) == 1000 and ends["draw"] == 0
