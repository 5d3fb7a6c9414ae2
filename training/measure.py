"""Measure a trained player: its potting rate on the one-shot task against the random
player's, and its win rate in full games (Wilson 95 % intervals).

``python -m training.measure training/checkpoints/ppo_pot --shots 400 --games 40 --out runs/measure``

The potting task is the training task (``PotTaskEnv(n=(1, 7), opponent_n=(0, 7))``) at
full Table I noise; every player shoots from the same ``--shots`` tables (seeded).
``random`` is the uniform player over the action box; ``random-candidate`` picks a legal
candidate shot uniformly (what the mask alone is worth). Full games are matches under
the course rotation (``evaluation.play_match``, one worker, resumable in ``OUT/vs-<b>/``).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

import agents
from agents.core import reset_player
import evaluation
from evaluation.config import prepare
from pool_marl.seeding import derive_seed
from evaluation.stats import wilson
from pool_marl import Action, decode_observation
from pool_marl.wrappers import LearnerView, PotTaskEnv


class RandomCandidate(agents.BasePolicy):
    """A uniformly random legal candidate shot (the discrete mode's mask alone)."""

    name = "random-candidate"

    def act(self, observation: np.ndarray) -> np.ndarray:
        view = LearnerView(actions="discrete", rules=self.rules)
        state = decode_observation(observation)
        i = int(self.rng.choice(np.flatnonzero(view.mask(state))))
        action = view.to_action(i, state)
        return action if isinstance(action, Action) else np.asarray(action, dtype=np.float64)


def potting_rate(player: Any, shots: int, seed: int, noise: float = 1.0) -> dict[str, Any]:
    """The player's legal own pots on ``shots`` seeded one-shot tables."""
    env = PotTaskEnv(n=(1, 7), opponent_n=(0, 7), noise=noise, observation="raw", actions="box")
    potted = 0
    for k in range(shots):
        obs, _ = env.reset(seed=derive_seed(seed, k))
        if hasattr(player, "reset"):
            reset_player(player, derive_seed(seed, k, 1))
        potted += int(env.step(player.act(obs))[4]["potted"])
    lo, hi = wilson(potted, shots)
    return {"shots": shots, "potted": potted, "rate": potted / shots, "ci95": [lo, hi]}


def pct(d: dict[str, Any]) -> str:
    return f"{100 * d['rate']:.1f} % [{100 * d['ci95'][0]:.1f}, {100 * d['ci95'][1]:.1f}]"


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m training.measure", description=__doc__.split("\n\n")[0])
    p.add_argument("player", help="a checkpoint directory (or any player spec)")
    p.add_argument("--shots", type=int, default=400)
    p.add_argument("--games", type=int, default=40, help="full games against each opponent (a multiple of 4)")
    p.add_argument("--opponents", nargs="*", default=["random", "basic"])
    p.add_argument("--seed", type=int, default=9)
    p.add_argument("--out", default="runs/measure", help="output folder (default runs/measure)")
    a = p.parse_args(argv)
    try:
        return measure(a)
    except (ValueError, OSError) as e:  # a player, --games or a folder of the user's: one line
        print(f"training.measure: {e}", file=sys.stderr)
        return 2


def _check(a: argparse.Namespace, out: Path) -> Any:
    """Every check of the run before anything is measured or written: the player (built
    once, a broken checkpoint refused), ``--shots``, and each match as
    :func:`evaluation.config.prepare` checks it (players, games, a folder to resume)."""
    if a.shots < 1:
        raise ValueError(f"--shots: at least 1, got {a.shots}")
    player = agents.make(a.player, seed=0)
    for opp in a.opponents:
        prepare("match", [a.player, opp], a.games, derive_seed(a.seed, len(opp)), evaluation.GameSettings(),
                out / f"vs-{opp}")
    return player


def measure(a: argparse.Namespace) -> int:
    out = Path(a.out)
    learned = _check(a, out)
    out.mkdir(parents=True, exist_ok=True)
    report: dict[str, Any] = {"player": a.player, "seed": a.seed, "potting": {}, "games": {}}
    for name, player in ((a.player, learned), ("random", agents.make("random", seed=0)),
                         ("random-candidate", RandomCandidate(seed=0))):
        report["potting"][name] = r = potting_rate(player, a.shots, a.seed)
        print(f"potting, {a.shots} shots at Table I noise: {name}: {pct(r)}", flush=True)
    for opp in a.opponents:
        m = evaluation.play_match(a.player, opp, games=a.games, seed=derive_seed(a.seed, len(opp)),
                                  out=out / f"vs-{opp}", runner=evaluation.Runner(workers=1), progress=True)
        t = m.stats.agents[0].overall
        report["games"][opp] = {"games": t.games, "wins": t.wins, "draws": t.draws, "losses": t.losses,
                                "rate": t.win_rate, "ci95": list(t.interval)}
        print(f"full games vs {opp}: {pct(report['games'][opp])} ({t.wins}-{t.draws}-{t.losses})", flush=True)
    (out / "measure.json").write_text(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
