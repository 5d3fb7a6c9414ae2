"""The game is the same on another CPU: seeded games of random actions under both
rulesets (breaks, noise, ball in hand, every judge) give bit-identical tables, events
and judgements here and in a process built for another CPU (numba's generic x86-64
target and numpy's dispatch without AVX-512, AVX2, FMA3 and AVX), and the other way
round when this process is the reduced one. Only the two builds' outputs are compared,
both computed in this run: nothing here is a stored float.

The other build compiles the physics afresh (about two and a half minutes in a new
clone), so the comparison is ``-m slow``: CI runs it from both sides (``.ci/run``).
Run as a script, it prints the digest of those games (what the test compares).
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pool_marl import eight_ball_v0

GENERIC = "AVX512F AVX512CD AVX512_KNL AVX512_KNM AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL AVX512_SPR AVX2 FMA3 F16C AVX"


def digest(games: int = 3) -> str:
    """sha256 over every shot of ``games`` seeded random games per ruleset: the played
    action, the events' count, the final table's bytes and the judged outcome."""
    h = hashlib.sha256()
    for rules in ("classroom", "standard"):
        for seed in range(games):
            env = eight_ball_v0.env(rules=rules)
            env.reset(seed=seed)
            for k, agent in enumerate(env.agent_iter(max_iter=80)):
                _, _, term, trunc, _ = env.last()
                if term or trunc:
                    env.step(None)
                    continue
                space = env.action_space(agent)
                space.seed(seed * 1000 + k)
                env.step(space.sample())
                out, state = env.unwrapped.last_outcome, env.unwrapped.table_state
                ev = out.shot
                h.update(repr((ev.action, ev.n_events, ev.first_contact, ev.first_contact_time, ev.cushions,
                               ev.pocketed, out.fouls, out.end, out.winner, out.to_info().get("placed"))).encode())
                h.update(np.ascontiguousarray(state.xy).tobytes() + state.pocketed.tobytes())
            env.close()
    return h.hexdigest()


def other_cpu_env() -> dict[str, str]:
    """This process's environment, switched to the other build: generic and reduced if
    this one is the host's, the host's if this one is reduced."""
    env = dict(os.environ)
    if env.get("NUMBA_CPU_NAME") == "generic" or env.get("NPY_DISABLE_CPU_FEATURES"):
        env.pop("NUMBA_CPU_NAME", None)
        env.pop("NPY_DISABLE_CPU_FEATURES", None)
    else:
        env.update(NUMBA_CPU_NAME="generic", NPY_DISABLE_CPU_FEATURES=GENERIC)
    return env


@pytest.mark.slow
def test_games_are_bit_identical_on_another_cpu_build():
    here = digest()
    there = subprocess.run([sys.executable, str(Path(__file__).resolve())], env=other_cpu_env(),
                           capture_output=True, text=True, timeout=900, check=True).stdout.split()[-1]
    assert there == here


def test_the_digest_sees_a_difference():
    """A digest that could not fail would prove nothing: another number of games or
    another seed changes it."""
    assert digest(1) != digest(2)


if __name__ == "__main__":
    print(digest())
