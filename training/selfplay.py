"""The self-play loop: a population of snapshots, opponent sampling, and a league that
grows by one generation at a time (old pairs are never replayed), with Bradley-Terry
ratings and intervals over generations.

Each generation: the learner trains for ``stage`` steps (a :class:`training.config.TrainConfig`,
the same configuration type and defaults as ``training.ppo``, every field an option)
against opponents drawn from the population (``latest``, ``uniform`` over the past, or
``pfsp``: prioritised fictitious self-play, weight ``loss_rate ** 2`` per snapshot, the
learner's loss rate against it counted as it trains); it is saved as a checkpoint (a
player directory: ``agents.make(OUT/gen_003)``, ``pool-arena match OUT/gen_003
random``), which plays ``games`` games against every earlier generation and every
anchor, and the ratings are refitted and printed. The league is an ``evaluation``
league folder (``OUT/league``) grown by one player a generation: only the new pairs are
played (``pool-arena league NAME=DIR --out OUT/league`` grows it by a player of your own
with the same settings). Then the generation is gated: a match against the best player
so far (at first the first anchor; ``OUT/gates/gen_003``) stopped by the sequential
test of :mod:`evaluation.sprt` (``--gate ELO0,ELO1 --gate-alpha --gate-beta``, at most
``--gate-games``); it becomes the best only if the test accepts H1 (``--sampling best``
trains against the best alone). ``OUT/config.json`` holds the configuration,
``OUT/ratings.json`` the rating history, ``OUT/gates.json`` what each gate said,
``OUT/best.json`` the best player, ``OUT/ratings.png`` the plot, ``OUT/curve.csv`` the
learner's training games (won or not) and ``OUT/tb`` the TensorBoard scalars
(:mod:`training.eventlog`).
``--seeds 0,1,2`` runs one per seed and plots the learner's win rate with a band.

``python -m training.selfplay --steps 8000 --stage 2000 --out runs/selfplay`` (4
generations; needs the RL extra: the learner is :class:`training.ppo.PPOLearner`).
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
from pool_marl.seeding import derive_seed
from evaluation.interrupt import first_only
from evaluation.plot import integer_ticks
from evaluation.settings import GameSettings
from evaluation.sprt import Sprt
from training.config import SAMPLING, SELFPLAY, TrainConfig, add_arguments, check_run, prepare_run
from training.eventlog import EventLog
from training.pickled import TRUST_HELP, check_pickle
from training.ppo import AGENT_FILE, read_curve, write_curve
from training.seeds import CURVE, SEEDS_HELP, planned_runs, plot_seeds


class Learner(Protocol):
    """What the loop trains: ``learn`` plays ``steps`` learner steps in ``env``;
    ``save`` writes the current policy as a player directory; ``restore`` continues from
    what ``save`` wrote there (``--resume``). Optional, for the curve and the run log:
    ``episodes()`` (the finished training games as ``(step, return, won, noise_scale)``)
    and ``losses()`` (scalars since the last call)."""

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
        self.best = 0  # what "best" sampling draws: the first player until a gate says otherwise

    def add(self, label: str, player: Any) -> None:
        self.labels.append(label)
        self.players.append(player)
        self.losses.append(1.0)  # a prior of one loss in two games: an untried snapshot is a 50 % threat
        self.games.append(2.0)

    def set_best(self, label: str) -> None:
        """Make the player ``label`` the one ``best`` sampling draws."""
        self.best = self.labels.index(label)

    def loss_rates(self) -> np.ndarray:
        return np.array(self.losses) / np.array(self.games)

    def probabilities(self) -> np.ndarray:
        n = len(self.players)
        if n == 0:
            raise RuntimeError("the opponent pool is empty: add a player first")
        if self.sampling in ("latest", "best"):
            p = np.zeros(n)
            p[-1 if self.sampling == "latest" else self.best] = 1.0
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


@attrs.frozen
class GateRow:
    """What the gate said about a generation.

    Attributes:
        generation: the generation tested. label: its player. against: the best before
        it (None: there was none, or no gate). test: the sequential test as text, e.g.
        ``SPRT [0, 100] accepted H1 after 24 games (LLR 2.96, bounds [-2.94, 2.94])``
        (empty without a test). decision: ``"H1"`` (the new best), ``"H0"``, or None
        (undecided, or no test). llr, games: the test's ratio and games. best: the
        best player after it.
    """

    generation: int
    label: str
    against: str | None
    test: str
    decision: str | None
    llr: float | None
    games: int
    best: str

    def line(self) -> str:
        if self.against is None:
            return f"gate: {self.label} is the best ({'no gate' if not self.test else 'no best before it'})"
        verdict = f"{self.label} is the best now" if self.decision == "H1" else f"{self.against} stays the best"
        return f"gate: {self.label} vs {self.against} (the best): {self.test}: {verdict}"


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


DONE = "ratings.json"
"""A generation's folder holds this once its league games are played: it is finished."""
POOL = "pool.json"
"""The opponent pool's loss counts after the last finished generation."""
GATES = "gates.json"
"""What the gate said about every finished generation (:class:`GateRow`)."""
BEST = "best.json"
"""The best player after the last finished generation: ``{"label", "spec", "generation"}``."""


def gate(config: TrainConfig, new: PlayerSpec, best: PlayerSpec | None, generation: int, out: Path,
         settings: GameSettings, runner: Runner) -> GateRow:
    """Test generation ``new`` against the ``best`` so far (a match in
    ``OUT/gates/<label>``, stopped by its SPRT, resumed like any match): it becomes the
    best only if the test accepts H1."""
    if config.gate is None or best is None:
        return GateRow(generation, new.label, None, "" if config.gate is None else "no test", None, None, 0,
                       new.label)
    test = Sprt(*config.gate, config.gate_alpha, config.gate_beta)
    result = evaluation.play_match(new, best, games=config.gate_games, seed=derive_seed(config.seed, 3000 + generation),
                                   out=out / "gates" / new.label, settings=settings, runner=runner, sprt=test)
    status = result.sprt
    return GateRow(generation, new.label, best.label, str(status), status.decision, status.llr, status.games,
                   new.label if status.decision == "H1" else best.label)


def _generation(label: str) -> int | None:
    """The generation a label names (``gen_003``: 3), None for an anchor."""
    return int(label[4:]) if label.startswith("gen_") and label[4:].isdigit() else None


def finished_generations(out: str | Path) -> int:
    """How many generations of the run in ``out`` are finished (1, 2, ... in order)."""
    gen = 0
    while (Path(out) / f"gen_{gen + 1:03d}" / DONE).is_file():
        gen += 1
    return gen


def _curve_rows(out: Path, upto: int) -> list[tuple[int, float, float, float]]:
    """The stored training games of a run, up to step ``upto``."""
    if not (out / CURVE).is_file():
        return []
    return [r for r in read_curve(out / CURVE) if r[0] <= upto]


def run(config: TrainConfig, learner: Learner, pool: OpponentPool, out: str | Path, *,
        runner: Runner | None = None, echo: Callable[[str], None] = print, resume: bool = False) -> list[LeagueRow]:
    """Train ``config.generations`` generations of ``config.stage`` steps (the last one
    what is left of ``config.steps``), growing the pool and the league (``OUT/league``,
    an ``evaluation`` league folder that ``pool-arena report`` reads) and gating each
    generation against the best so far (:func:`gate`); the rating history.

    A folder that already holds a run is refused unless ``resume``; then the run goes on
    after its last finished generation (its configuration must be the stored one but for
    ``steps``, which may grow): the learner restored from that generation's checkpoint,
    the pool, the league, the curve and the history as they were. A generation stopped
    while training is trained again; one stopped in its league games (its checkpoint
    saved) plays the rest of them.
    """
    out = Path(out)
    prepare_run(out, config, resume=resume)
    meta = config.to_dict()
    done = min(finished_generations(out), config.generations) if resume else 0
    league_settings = GameSettings(config.league_game, decision_timeout=None)
    players: list[PlayerSpec] = [PlayerSpec(name) for name in config.anchors]
    for k, name in enumerate(config.anchors):
        pool.add(name, agents.make(name, seed=derive_seed(config.seed, 1000 + k), rules=config.rules))
    history: list[LeagueRow] = []
    gates: list[GateRow] = []
    best = players[0] if players else None
    trained = 0
    if done:
        for gen in range(1, done + 1):
            path = out / f"gen_{gen:03d}"
            players.append(PlayerSpec(str(path), label=path.name))
            pool.add(path.name, agents.make(str(path), seed=derive_seed(config.seed, 2000 + gen)))
        history = [LeagueRow(**h) for h in json.loads((out / "ratings.json").read_text())] \
            if (out / "ratings.json").is_file() else []
        history = [h for h in history if h.generation <= done]
        if (out / GATES).is_file():
            gates = [GateRow(**g) for g in json.loads((out / GATES).read_text()) if g["generation"] <= done]
        if gates:
            best = next(p for p in players if p.label == gates[-1].best)
        else:  # a run from before gates: every generation was the best
            best = players[-1]
        if (out / POOL).is_file():
            pool.restore_counts(json.loads((out / POOL).read_text()))
        learner.restore(out / f"gen_{done:03d}")
        trained = min(done * config.stage, config.steps)
    if best is not None:
        pool.set_best(best.label)
    curve = _curve_rows(out, trained) if resume else []
    if resume:
        echo(f"resuming after generation {done} of {config.generations}")
    log = EventLog(out)
    for gen in range(done + 1, config.generations + 1):
        path = out / f"gen_{gen:03d}"
        steps = min(config.stage, config.steps - (gen - 1) * config.stage)
        if resume and (path / PLAYER_FILE).is_file():  # saved, stopped in its league: play the rest of it
            learner.restore(path)
        else:
            learner.learn(steps)
            path = learner.save(path, {"selfplay": meta, "generation": gen})
        trained += steps
        new = [r for r in getattr(learner, "episodes", list)() if curve == [] or r[0] > curve[-1][0]]
        curve += new
        players.append(PlayerSpec(str(path), label=path.name))
        pool.add(path.name, agents.make(str(path), seed=derive_seed(config.seed, 2000 + gen)))
        rows: list[LeagueRow] = []
        if len(players) >= 2:
            result = evaluation.run_league(players, games=config.games, seed=config.seed, out=out / "league",
                                           settings=league_settings, runner=runner or Runner(workers=1))
            rows = [LeagueRow(gen, r.label, r.rating, r.lo, r.hi, r.tally.games) for r in result.ratings]
        history.extend(rows)
        verdict = gate(config, players[-1], best, gen, out, league_settings, runner or Runner(workers=1))
        gates.append(verdict)
        best = next(p for p in players if p.label == verdict.best)
        pool.set_best(best.label)
        dumped = [attrs.asdict(r) for r in history]
        (out / "ratings.json").write_text(json.dumps(dumped, indent=1))
        (out / GATES).write_text(json.dumps([attrs.asdict(g) for g in gates], indent=1))
        (out / BEST).write_text(json.dumps({"label": best.label, "spec": best.spec,
                                            "generation": _generation(best.label)}, indent=1))
        (out / POOL).write_text(json.dumps(pool.counts(), indent=1))
        write_curve(curve, out / CURVE, "won")
        if rows:
            plot_ratings(history, out / "ratings.png")
        scalars = {f"league/{r.label}": r.rating for r in rows}
        if new:
            scalars.update({"train/won_rate": float(np.mean([r[2] for r in new])),
                            "train/episode_return": float(np.mean([r[1] for r in new])),
                            "train/episodes": float(len(new))})
        scalars.update(getattr(learner, "losses", dict)())
        if verdict.against is not None:
            scalars.update({"gate/accepted": float(verdict.decision == "H1"), "gate/llr": float(verdict.llr),
                            "gate/games": float(verdict.games)})
        scalars.update({f"pool/loss_rate/{lab}": float(r) for lab, r in zip(pool.labels, pool.loss_rates())})
        log.scalars(trained, scalars)
        (path / DONE).write_text(json.dumps([h for h in dumped if h["label"] == path.name], indent=1))
        rates = ", ".join(f"{lab} {100 * r:.0f}%" for lab, r in zip(pool.labels, pool.loss_rates()))
        echo(f"generation {gen}: learner loss rate vs pool: {rates}\n{ratings_table(rows)}\n{verdict.line()}\n")
    return history


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m training.selfplay", description=__doc__.split("\n\n")[0])
    add_arguments(p, SELFPLAY)
    p.add_argument("--seeds", help=SEEDS_HELP)
    p.add_argument("--trust", action="store_true", help=TRUST_HELP)
    p.add_argument("--out", default="runs/selfplay", help="the run folder (default runs/selfplay)")
    p.add_argument("--resume", action="store_true",
                   help="continue the run in --out after its last finished generation, with its stored "
                        "configuration (only --steps may change)")
    a = p.parse_args(argv)
    out = Path(a.out)
    try:
        runs = planned_runs(a, out)
        for folder, config in runs:  # every folder checked before any training
            check_run(folder, config, resume=a.resume)
            if config.init is not None:
                check_pickle(Path(config.init) / AGENT_FILE, trust=a.trust)
    except ValueError as e:
        print(f"training.selfplay: {e}", file=sys.stderr)
        return 2
    with first_only(exiting=True):
        folder = out
        try:
            from training.ppo import PPOLearner

            for folder, config in runs:
                pool = OpponentPool(config.sampling, seed=derive_seed(config.seed, 7))
                learner = PPOLearner.for_selfplay(pool, config, trust=a.trust)
                run(config, learner, pool, folder, resume=a.resume)
            if a.seeds:
                path = plot_seeds([f for f, _ in runs], out / "curves.png", "won",
                                  ylabel="learner's training games won (%)",
                                  title="self-play: the learner against its pool")
                print(f"learning curves over seeds {', '.join(str(c.seed) for _, c in runs)} -> {path}")
        except KeyboardInterrupt:
            n = finished_generations(folder)
            print(f"\ninterrupted: {n} finished generation{'s' * (n != 1)} kept in {folder}; "
                  "the same command with --resume continues", file=sys.stderr)
            return 130
        except (ValueError, OSError) as e:
            print(f"training.selfplay: {e}", file=sys.stderr)
            return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
