"""The self-play loop: a population of snapshots, opponent sampling, and a league that
grows by one generation at a time (old pairs are never replayed), with Bradley-Terry
ratings and intervals over generations.

Each generation: the learner trains for ``steps`` against opponents drawn from the
population (``latest``, ``uniform`` over the past, or ``pfsp``: prioritised fictitious
self-play, weight ``loss_rate ** 2`` per snapshot, the learner's loss rate against it
counted as it trains); it is saved as a checkpoint (a player directory:
``agents.make(OUT/gen_003)``, ``pool-arena match OUT/gen_003 random``), which plays
``games`` games against every earlier generation and every anchor, and the ratings are
refitted and printed. The league is an ``evaluation`` league folder (``OUT/league``)
grown by one player a generation: only the new pairs are played. ``OUT/ratings.json``
holds the rating history, ``OUT/ratings.png`` the plot.

``python -m training.selfplay --generations 4 --steps 2000 --out runs/selfplay`` (needs
the RL extra: the learner is :class:`training.ppo.PPOLearner`).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Protocol

import attrs
import numpy as np

import agents
import evaluation
from agents.core import reset_player
from agents.registry import PLAYER_FILE
from evaluation import PlayerSpec, Runner
from pool_marl.config import GameConfig, add_game_options
from pool_marl.noise import noise_spec
from pool_marl.seeding import derive_seed
from evaluation.interrupt import first_only
from evaluation.plot import integer_ticks
from evaluation.settings import GameSettings
from training.pickled import TRUST_HELP, check_pickle
from training.ppo import AGENT_FILE

SAMPLING = ("latest", "uniform", "pfsp")


class Learner(Protocol):
    """What the loop trains: ``learn`` plays ``steps`` learner steps in ``env``;
    ``save`` writes the current policy as a player directory; ``restore`` continues from
    what ``save`` wrote there (``--resume``)."""

    def learn(self, steps: int) -> None: ...

    def save(self, path: Path, settings: dict[str, Any]) -> Path: ...

    def restore(self, path: Path) -> None: ...


class OpponentPool:
    """The population of snapshots as one opponent: at each game (``reset``) it draws a
    snapshot, then plays its shots. ``record(result)`` counts the learner's result
    against the snapshot that played.

    Args:
        sampling: ``latest``, ``uniform`` or ``pfsp``.
        seed: seed of the draws.
    """

    name = "pool"

    def __init__(self, sampling: str = "pfsp", seed: int | None = None):
        if sampling not in SAMPLING:
            raise ValueError(f"sampling must be one of {SAMPLING}, got {sampling!r}")
        self.sampling = sampling
        self.rng = np.random.default_rng(seed)
        self.players: list[Any] = []
        self.labels: list[str] = []
        self.losses: list[float] = []
        self.games: list[float] = []
        self.current = -1

    def add(self, label: str, player: Any) -> None:
        self.labels.append(label)
        self.players.append(player)
        self.losses.append(1.0)  # a prior of one loss in two games: an untried snapshot is a 50 % threat
        self.games.append(2.0)

    def loss_rates(self) -> np.ndarray:
        return np.array(self.losses) / np.array(self.games)

    def probabilities(self) -> np.ndarray:
        n = len(self.players)
        if n == 0:
            raise RuntimeError("the opponent pool is empty: add a player first")
        if self.sampling == "latest":
            p = np.zeros(n)
            p[-1] = 1.0
        elif self.sampling == "uniform":
            p = np.full(n, 1.0 / n)
        else:
            w = self.loss_rates() ** 2 + 1e-6
            p = w / w.sum()
        return p

    def reset(self, seed: int | None = None) -> None:
        self.current = int(self.rng.choice(len(self.players), p=self.probabilities()))
        player = self.players[self.current]
        reset_player(player, seed)

    def act(self, observation: np.ndarray) -> Any:
        return self.players[self.current].act(observation)

    def record(self, result: float) -> None:
        """The learner's result (1 win, 0.5 draw, 0 loss) against the current snapshot."""
        if self.current >= 0:
            self.losses[self.current] += 1.0 - float(result)
            self.games[self.current] += 1.0

    def counts(self) -> dict[str, list[float]]:
        """The learner's loss counts per snapshot (what ``pfsp`` samples by), to resume."""
        return {"labels": list(self.labels), "losses": list(self.losses), "games": list(self.games)}

    def restore_counts(self, counts: dict[str, list[float]]) -> None:
        """Take back :meth:`counts` for the snapshots both know (matched by label)."""
        for label, lost, games in zip(counts["labels"], counts["losses"], counts["games"]):
            if label in self.labels:
                k = self.labels.index(label)
                self.losses[k], self.games[k] = float(lost), float(games)


@attrs.frozen
class LeagueRow:
    """One player's rating after a generation was added.

    Attributes:
        generation: the generation just added.
        label: the player. rating, lo, hi: Bradley-Terry rating (Elo scale, mean 0)
        and its 95 % interval. games: league games the player has played.
    """

    generation: int
    label: str
    rating: float
    lo: float
    hi: float
    games: int


def ratings_table(rows: Sequence[LeagueRow]) -> str:
    lines = ["| player | rating | 95% interval | games |", "|---|---|---|---|"]
    lines += [f"| {r.label} | {r.rating:+.0f} | {r.lo:+.0f} .. {r.hi:+.0f} | {r.games} |" for r in rows]
    return "\n".join(lines)


def plot_ratings(history: Sequence[LeagueRow], path: Path) -> None:
    """Each player's rating (with its interval) after every generation was added."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for label in dict.fromkeys(r.label for r in history):
        rows = [r for r in history if r.label == label]
        x = [r.generation for r in rows]
        ax.plot(x, [r.rating for r in rows], marker="o", label=label)
        ax.fill_between(x, [r.lo for r in rows], [r.hi for r in rows], alpha=0.15)
    integer_ticks(ax.xaxis)
    ax.set_xlabel("generation added")
    ax.set_ylabel("Bradley-Terry rating (Elo scale)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


@attrs.frozen
class SelfPlaySettings:
    """A self-play run (saved as ``OUT/selfplay.json`` and in every checkpoint).

    Attributes:
        generations: generations to train. steps: learner steps per generation.
        sampling: opponent sampling. games: league games per new pair (a multiple of 4).
        balls: the learner trains on ``RandomLayout(n=balls)`` tables (None: racks).
        anchors: fixed players in the pool and the league from the start.
        seed: the run's seed. noise: execution noise (training and league games).
        league_layout: the table every league game starts from (None: a rack).
        observation: the learner's observation mode. init: the checkpoint the learner
        starts from (None: fresh networks).
    """

    generations: int = 4
    steps: int = 2000
    sampling: str = "pfsp"
    games: int = 8
    balls: int | None = 3
    anchors: tuple[str, ...] = ("random",)
    seed: int = 0
    noise: bool | float | dict[str, float] = True
    league_layout: dict | None = None
    observation: str = "shots"
    init: str | None = None


DONE = "ratings.json"
"""A generation's folder holds this once its league games are played: it is finished."""
POOL = "pool.json"
"""The opponent pool's loss counts after the last finished generation."""


def finished_generations(out: str | Path) -> int:
    """How many generations of the run in ``out`` are finished (1, 2, ... in order)."""
    gen = 0
    while (Path(out) / f"gen_{gen + 1:03d}" / DONE).is_file():
        gen += 1
    return gen


def run(settings: SelfPlaySettings, learner: Learner, pool: OpponentPool, out: str | Path, *,
        runner: Runner | None = None, echo: Callable[[str], None] = print, resume: bool = False) -> list[LeagueRow]:
    """Train ``settings.generations`` generations, growing the pool and the league
    (``OUT/league``, an ``evaluation`` league folder that ``pool-arena report`` reads);
    the rating history.

    A folder that already holds a run is refused unless ``resume``; then the run goes on
    after its last finished generation (its settings must be the stored ones): the
    learner restored from that generation's checkpoint, the pool, the league and the
    history as they were. A generation stopped while training is trained again; one
    stopped in its league games (its checkpoint saved) plays the rest of them. Only
    ``generations`` may differ from the stored settings.
    """
    out = Path(out)
    meta = attrs.asdict(settings)
    stored = out / "selfplay.json"
    done = 0
    if stored.is_file():
        if not resume:
            raise ValueError(f"{out} already holds a self-play run: --resume continues it, or choose another --out")
        before, now = json.loads(stored.read_text()), json.loads(json.dumps(meta))
        diff = sorted(k for k in set(before) | set(now) if k != "generations" and before.get(k) != now.get(k))
        if diff:
            raise ValueError(f"{out}: the stored run has other settings ({', '.join(diff)}); resume it with its own "
                             "(only --generations may change)")
        done = min(finished_generations(out), settings.generations)
    out.mkdir(parents=True, exist_ok=True)
    stored.write_text(json.dumps(meta, indent=1))
    league_settings = GameSettings(GameConfig(noise=settings.noise, layout=settings.league_layout),
                                   decision_timeout=None)
    players: list[PlayerSpec] = [PlayerSpec(name) for name in settings.anchors]
    for k, name in enumerate(settings.anchors):
        pool.add(name, agents.make(name, seed=derive_seed(settings.seed, 1000 + k)))
    history: list[LeagueRow] = []
    if done:
        for gen in range(1, done + 1):
            path = out / f"gen_{gen:03d}"
            players.append(PlayerSpec(str(path), label=path.name))
            pool.add(path.name, agents.make(str(path), seed=derive_seed(settings.seed, 2000 + gen)))
        history = [LeagueRow(**h) for h in json.loads((out / "ratings.json").read_text())] \
            if (out / "ratings.json").is_file() else []
        history = [h for h in history if h.generation <= done]
        if (out / POOL).is_file():
            pool.restore_counts(json.loads((out / POOL).read_text()))
        learner.restore(out / f"gen_{done:03d}")
    if resume:
        echo(f"resuming after generation {done} of {settings.generations}")
    for gen in range(done + 1, settings.generations + 1):
        path = out / f"gen_{gen:03d}"
        if resume and (path / PLAYER_FILE).is_file():  # saved, stopped in its league: play the rest of it
            learner.restore(path)
        else:
            learner.learn(settings.steps)
            path = learner.save(path, {"selfplay": meta, "generation": gen})
        players.append(PlayerSpec(str(path), label=path.name))
        pool.add(path.name, agents.make(str(path), seed=derive_seed(settings.seed, 2000 + gen)))
        rows: list[LeagueRow] = []
        if len(players) >= 2:
            result = evaluation.run_league(players, games=settings.games, seed=settings.seed, out=out / "league",
                                           settings=league_settings, runner=runner or Runner(workers=1))
            rows = [LeagueRow(gen, r.label, r.rating, r.lo, r.hi, r.tally.games) for r in result.ratings]
        history.extend(rows)
        dumped = [attrs.asdict(r) for r in history]
        (out / "ratings.json").write_text(json.dumps(dumped, indent=1))
        (out / POOL).write_text(json.dumps(pool.counts(), indent=1))
        if rows:
            plot_ratings(history, out / "ratings.png")
        (path / DONE).write_text(json.dumps([h for h in dumped if h["label"] == path.name], indent=1))
        rates = ", ".join(f"{lab} {100 * r:.0f}%" for lab, r in zip(pool.labels, pool.loss_rates()))
        echo(f"generation {gen}: learner loss rate vs pool: {rates}\n{ratings_table(rows)}\n")
    return history


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m training.selfplay", description=__doc__.split("\n\n")[0])
    p.add_argument("--generations", type=int, default=4)
    p.add_argument("--steps", type=int, default=2000, help="learner steps per generation")
    p.add_argument("--sampling", choices=SAMPLING, default="pfsp")
    p.add_argument("--games", type=int, default=8, help="league games per new pair (a multiple of 4)")
    p.add_argument("--balls", type=int, default=3, help="balls per group on the training tables (0: full racks)")
    p.add_argument("--anchors", nargs="*", default=["random"])
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--observation", choices=("shots", "canonical"), default="shots",
                   help="the learner's observation (see training.ppo)")
    p.add_argument("--init", help="a training.ppo checkpoint the learner starts from (e.g. the potting player); "
                                  "unpickles its skrl_agent.pkl, which runs code stored in it")
    p.add_argument("--trust", action="store_true", help=TRUST_HELP)
    p.add_argument("--out", default="runs/selfplay")
    p.add_argument("--resume", action="store_true",
                   help="continue the run in --out after its last finished generation (same settings)")
    add_game_options(p, ("noise",))
    a = p.parse_args(argv)
    try:
        noise = noise_spec(GameConfig.from_args(a).noise)
    except ValueError as e:
        print(f"training.selfplay: {e}", file=sys.stderr)
        return 2
    if a.init is not None:
        try:
            check_pickle(Path(a.init) / AGENT_FILE, trust=a.trust)
        except ValueError as e:
            print(f"training.selfplay: {e}", file=sys.stderr)
            return 2
    settings = SelfPlaySettings(a.generations, a.steps, a.sampling, a.games, a.balls or None, tuple(a.anchors), a.seed,
                                noise=noise, observation=a.observation, init=a.init)
    with first_only(exiting=True):
        try:
            from training.ppo import PPOLearner

            pool = OpponentPool(settings.sampling, seed=derive_seed(settings.seed, 7))
            learner = PPOLearner.for_selfplay(pool, balls=settings.balls, seed=settings.seed, noise=settings.noise,
                                              observation=settings.observation, init=settings.init, trust=a.trust)
            run(settings, learner, pool, a.out, resume=a.resume)
        except KeyboardInterrupt:
            n = finished_generations(a.out)
            print(f"\ninterrupted: {n} finished generation{'s' * (n != 1)} kept in {a.out}; "
                  "the same command with --resume continues", file=sys.stderr)
            return 130
        except (ValueError, OSError) as e:
            print(f"training.selfplay: {e}", file=sys.stderr)
            return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
