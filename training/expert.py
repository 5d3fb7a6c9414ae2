"""Expert iteration for the learned-value player (:mod:`agents.value_player`): the search
plays itself, a value network learns who wins from each table, the search plays with it.

Generation 0 is the champion's search valuing a table by its ball counts alone
(``--start champion-no-position``: no knowledge of position, the value is learned from
self-play alone), or the champion itself (``--start champion``: its hand-written
position value is imitated by the first fit, then improved on by self-play). Each
generation ``k`` then:

1. **self-play**: the current best plays ``games`` games against itself (Table I noise,
   the breaker's group alternating); every table it decided from is kept with the result
   of its game for the seat to shoot (``data/gen_<k-1>.jsonl``, a line a game, written
   as each game finishes);
2. **fit**: a fresh network is fitted to the tables of the last ``window`` generations
   of self-play (:mod:`training.value_fit`; whole games held out to stop on);
3. **checkpoint**: ``gen_<k>/`` is a player directory (``agents.make(OUT/gen_003)``,
   ``pool-arena match OUT/gen_003 basic_pro``) with ``fit.json`` (its losses);
4. **curve**: it plays ``curve_games`` games against the fixed ``reference`` (the
   learning curve, ``curve.csv``; generation 0 is measured first);
5. **gate**: it plays the best so far under a sequential test
   (:class:`evaluation.sprt.Sprt`, at most ``gate_games`` games) and becomes the best if
   the test accepts it (H1), or if undecided at the cap with the ratio leaning to it.

``OUT/config.json`` holds the configuration (a used folder is refused; ``--resume``
continues a run, finished games, fits and matches kept), ``OUT/best.json`` the best
generation and every gate's result, ``OUT/tb`` TensorBoard scalars. ``--seeds 0,1,2``
runs one per seed (``OUT/seed_<s>``) and plots the curves with their band
(``OUT/curves.png``, ``OUT/curves.csv``).

``python -m training.expert --generations 3 --games 96 --out runs/expert`` (the default
install: numpy only).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import multiprocessing
import multiprocessing.pool
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import attrs
import numpy as np

import agents
from agents.registry import PLAYER_FILE
from agents.table_features import table_features
from agents.value_net import save as save_weights
from agents.value_net import stack
from agents.value_player import KIND, WEIGHTS
from evaluation import PlayerSpec, Runner
from evaluation.game import play_game
from evaluation.interrupt import first_only
from evaluation.match import play_match
from evaluation.settings import GameSettings
from evaluation.sprt import Sprt
from pool_marl import cores
from pool_marl.config import GameConfig
from pool_marl.observation import decode
from pool_marl.records import SCHEMA_VERSION
from pool_marl.rules import get_ruleset
from pool_marl.seeding import derive_seed
from pool_marl.table_state import SEATS, Group, TableState
from training.config import _one_of, _positive, _unit
from training.eventlog import EventLog
from training.seeds import parse_seeds, plot_band, seed_folder
from training.value_fit import FitConfig, fit

CONFIG_FILE = "config.json"
BEST_FILE = "best.json"
CURVE_FILE = "curve.csv"
STARTS = ("champion-no-position", "champion")
"""Generation 0: the champion's search valuing a table by its ball counts alone (the
value is learned from self-play only), or the champion itself (its hand-written
position value is imitated first, then improved on by self-play)."""


def _multiple_of_4(_: Any, a: attrs.Attribute, v: int) -> None:
    if v < 4 or v % 4:
        raise ValueError(f"{a.name}: expected a positive multiple of 4 (the seat and group rotation), got {v}")


def _field(default: Any, help: str, validator: Any = _positive) -> Any:
    return attrs.field(default=default, validator=validator, converter=type(default),
                       metadata={"help": help})


@attrs.frozen
class ExpertConfig:
    """An expert-iteration run; each field's help text is its ``--option``'s."""

    seed: int = _field(0, "the run's seed: self-play and match seeds, the networks' initialisation",
                       validator=None)
    rules: str = _field("classroom", "the ruleset trained and played under", validator=None)
    start: str = _field(STARTS[0], "generation 0: champion-no-position (the search valuing a table by its ball "
                                   "counts: the value learned from self-play alone) or champion (imitate its "
                                   "hand-written position value first)", validator=_one_of(STARTS))
    generations: int = _field(3, "learned generations (a resumed run may raise it)")
    games: int = _field(96, "self-play games a generation", validator=_multiple_of_4)
    window: int = _field(3, "generations of self-play the network is fitted to (the latest)")
    budget: float = _field(780.0, "the search's simulation budget a decision (the champion's default)")
    hidden: int = _field(16, "units a pot line")
    head: int = _field(32, "units after pooling")
    learning_rate: float = _field(3e-3, "Adam's step size")
    epochs: int = _field(60, "most passes over the data a fit")
    l2: float = _field(1e-4, "weight decay", validator=None)
    reference: str = _field("basic_pro", "the fixed player of the learning curve", validator=None)
    curve_games: int = _field(24, "games of each generation against the reference", validator=_multiple_of_4)
    gate_games: int = _field(24, "most games of a gate against the best", validator=_multiple_of_4)
    gate_elo: str = _field("0,50", "the gate's sequential test: elo0,elo1", validator=None)
    target_mix: float = _field(0.5, "a table's target: this share of its game's result, the rest the search's "
                                    "estimate of its chosen shot (1: the result alone)", validator=_unit)
    workers: int = _field(2, "parallel games")

    def __attrs_post_init__(self) -> None:
        get_ruleset(self.rules)
        Sprt.from_text(self.gate_elo)

    def fit_config(self) -> FitConfig:
        return FitConfig(hidden=self.hidden, head=self.head, lr=self.learning_rate, epochs=self.epochs, l2=self.l2)

    def to_dict(self) -> dict[str, Any]:
        return attrs.asdict(self)


MAY_CHANGE = frozenset({"generations", "workers"})


# -- self-play ---------------------------------------------------------------------------
class Recording:
    """A player that keeps every table it decides from (what the value learns from)."""

    def __init__(self, inner: Any):
        self.inner, self.tables, self.values = inner, [], []

    def reset(self, seed: int | None = None) -> None:
        self.inner.reset(seed)

    def act(self, observation: np.ndarray) -> Any:
        self.tables.append(decode(observation))
        action = self.inner.act(observation)
        self.values.append(getattr(self.inner, "last_value", None))
        return action


def encode_table(s: TableState) -> dict[str, Any]:
    return {"xy": s.xy.tolist(), "pocketed": s.pocketed.astype(int).tolist(), "shooter": s.shooter,
            "groups": [None if g is None else str(g) for g in s.groups], "shot_count": s.shot_count,
            "ball_in_hand": None if s.ball_in_hand is None else str(s.ball_in_hand), "break_shot": s.break_shot}


def decode_table(d: dict[str, Any], rules: str) -> TableState:
    return TableState(d["xy"], np.array(d["pocketed"], dtype=bool), int(d["shooter"]),
                      tuple(None if g is None else Group(g) for g in d["groups"]), int(d["shot_count"]),
                      d["ball_in_hand"], bool(d["break_shot"]), rules)


def _selfplay_game(job: tuple[str, dict, str, int, int]) -> dict[str, Any]:
    """One self-play game of ``spec``: its tables, each with the shooter's result."""
    spec, params, rules, seed, index = job
    c0 = time.process_time()
    players = tuple(Recording(agents.make(spec, rules=rules, **params)) for _ in range(2))
    record = play_game(players, seed, GameSettings(GameConfig(rules=rules), decision_timeout=None),
                       group=("solid", "stripe")[index % 2])
    winner = None if record.winner is None else SEATS.index(record.winner)
    kept = [(t, v) for p in players for t, v in zip(p.tables, p.values) if not t.break_shot and t.shot_count > 0]
    results = [0.5 if winner is None else float(winner == t.shooter) for t, _ in kept]
    return {"game": index, "seed": seed, "winner": winner, "end": record.end,
            "tables": [encode_table(t) for t, _ in kept], "results": results, "searched": [v for _, v in kept],
            "cpu_s": round(time.process_time() - c0, 3)}


def targets(games: list[tuple[int, dict]], mix: float) -> np.ndarray:
    """Each table's target: ``mix`` times the shooter's result plus ``1 - mix`` times
    the search's value of the shot it chose (the result alone where there is none)."""
    y = []
    for _, g in games:
        for r, v in zip(g["results"], g.get("searched") or [None] * len(g["results"])):
            y.append(r if v is None else mix * r + (1 - mix) * min(max(v, 0.0), 1.0))
    return np.array(y, dtype=np.float64)


def read_games(path: Path) -> list[dict]:
    """The finished games of a self-play file (a line cut short by an interruption is
    left out: that game is played again)."""
    games = {}
    if path.exists():
        for line in path.read_text().splitlines():
            try:
                g = json.loads(line)
                games[int(g["game"])] = g
            except (ValueError, KeyError, TypeError):
                continue
    return [games[i] for i in sorted(games)]


def spawn_pool(workers: int) -> multiprocessing.pool.Pool:
    """The worker processes self-play games are played on (spawned: no state of this
    process), each with its share of the cores for its search's batch threads."""
    return multiprocessing.get_context("spawn").Pool(workers, initializer=cores.set_threads,
                                                     initargs=(cores.share(workers),))


def selfplay(path: Path, spec: str, params: dict, config: ExpertConfig, generation: int,
             pool: multiprocessing.pool.Pool | None = None) -> list[dict]:
    """The generation's self-play games (resumed from ``path``, a line a game), played on
    ``pool``, else on a :func:`spawn_pool` of ``config.workers`` started for them (in this
    process for 1 worker or 1 game)."""
    done = {g["game"]: g for g in read_games(path)}
    jobs = [(spec, params, config.rules, derive_seed(config.seed, 1000 + generation, i), i)
            for i in range(config.games) if i not in done]
    if jobs:
        print(f"self-play {generation}: {len(jobs)} of {config.games} games by {spec}", file=sys.stderr, flush=True)
    own = pool is None and config.workers > 1 and len(jobs) > 1
    with open(path, "a") as f, (spawn_pool(min(config.workers, len(jobs))) if own
                                else contextlib.nullcontext(pool)) as pool:
        for g in (pool.imap_unordered(_selfplay_game, jobs) if pool is not None else map(_selfplay_game, jobs)):
            f.write(json.dumps(g) + "\n")
            f.flush()
            done[g["game"]] = g
    return [done[i] for i in sorted(done)]


# -- the run -----------------------------------------------------------------------------
def _write_checkpoint(folder: Path, params: dict, config: ExpertConfig, info: dict) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    save_weights(folder / WEIGHTS, params)
    (folder / "fit.json").write_text(json.dumps(info, indent=1))
    (folder / PLAYER_FILE).write_text(json.dumps(
        {"schema_version": SCHEMA_VERSION, "player": KIND, "params": {"budget": config.budget}}, indent=1))


def _match(a: PlayerSpec, b: PlayerSpec, games: int, seed: int, out: Path, config: ExpertConfig,
           sprt: Sprt | None = None):
    settings = GameSettings(GameConfig(rules=config.rules), decision_timeout=None)
    return play_match(a, b, games=games, seed=seed, out=out, settings=settings, runner=Runner(workers=config.workers, backend="serial" if config.workers == 1 else "process"),
                      sprt=sprt)


def _folder(out: Path, generation: int) -> Path | None:
    """A generation's checkpoint folder; None for generation 0 (the start player)."""
    return None if generation == 0 else out / f"gen_{generation:03d}"


def _spec(folder: Path | None, config: ExpertConfig, label: str) -> PlayerSpec:
    if folder is None:
        return PlayerSpec(config.start, {"budget": config.budget}, label=label)
    return PlayerSpec(str(folder), label=label)


def _curve_point(out: Path, gen: int, spec: PlayerSpec, config: ExpertConfig, log: EventLog) -> float:
    result = _match(spec, PlayerSpec(config.reference), config.curve_games, derive_seed(config.seed, 2000),
                    out / "curve" / f"gen_{gen:03d}", config)
    rows = {}
    curve = out / CURVE_FILE
    if curve.exists():
        rows = {int(r.split(",")[0]): r for r in curve.read_text().splitlines()[1:] if r.strip()}
    s = result.stats.agents[0].overall
    rows[gen] = f"{gen},{result.win_rate:.4f},{len(result.records)}"
    curve.write_text("generation,win_rate,games\n" + "\n".join(rows[k] for k in sorted(rows)) + "\n")
    log.scalars(gen, {"curve/win_rate_vs_reference": result.win_rate})
    print(f"generation {gen} vs {config.reference}: {100 * result.win_rate:.1f} % of {len(result.records)} "
          f"({s.wins}-{s.draws}-{s.losses})", file=sys.stderr, flush=True)
    return result.win_rate


def check_folder(out: Path, config: ExpertConfig, resume: bool) -> None:
    """A fresh run refuses a used folder; ``resume`` needs the stored run's settings
    (but :data:`MAY_CHANGE`). ``ValueError``, one line."""
    file = out / CONFIG_FILE
    if not resume:
        if out.exists() and any(out.iterdir()):
            raise ValueError(f"{out} is not empty: --resume continues the run there, or choose another --out")
        return
    if not file.is_file():
        raise ValueError(f"{out}: no run to resume (no {CONFIG_FILE})")
    then = {**ExpertConfig().to_dict(), **json.loads(file.read_text())}  # a key added since: its default
    now = config.to_dict()
    diff = sorted(k for k in now if k not in MAY_CHANGE and now[k] != then.get(k))
    if diff:
        raise ValueError(f"{out}: the stored run has other settings ({', '.join(diff)}); resume it with its own")


def run(out: str | Path, config: ExpertConfig, *, resume: bool = False) -> dict[str, Any]:
    """Run (or continue) the expert iteration in ``out``; the best generation's record."""
    out = Path(out)
    check_folder(out, config, resume)
    out.mkdir(parents=True, exist_ok=True)
    (out / CONFIG_FILE).write_text(json.dumps(config.to_dict(), indent=1))
    (out / "data").mkdir(exist_ok=True)
    best_file = out / BEST_FILE
    best = json.loads(best_file.read_text()) if best_file.exists() else {"generation": 0, "gates": []}
    log = EventLog(out)
    rules = get_ruleset(config.rules)
    if not (out / CURVE_FILE).exists() or "\n0," not in (out / CURVE_FILE).read_text():
        _curve_point(out, 0, _spec(None, config, "gen_000"), config, log)
    for gen in range(1, config.generations + 1):
        folder = _folder(out, gen)
        if not (folder / WEIGHTS).exists():
            spec = _spec(_folder(out, best["generation"]), config, "best")
            selfplay(out / "data" / f"gen_{gen - 1:03d}.jsonl", spec.spec, spec.params, config, gen - 1)
            games = [(g, x) for g in range(max(0, gen - config.window), gen)
                     for x in read_games(out / "data" / f"gen_{g:03d}.jsonl")]
            c0 = time.process_time()
            tables = [table_features(decode_table(t, config.rules), rules) for _, x in games for t in x["tables"]]
            y = targets(games, config.target_mix)
            ids = np.array([1000 * g + x["game"] for g, x in games for _ in x["tables"]])
            result = fit(stack(tables), y, ids, config.fit_config(), np.random.default_rng(derive_seed(config.seed, 3000, gen)))
            info = {"generation": gen, "tables": len(y), "games": len(games), "trained_on": sorted({g for g, _ in games}),
                    "best_epoch": result.best_epoch, "train_loss": result.train_loss,
                    "held_out_loss": result.held_out_loss, "fit_cpu_s": round(time.process_time() - c0, 1)}
            _write_checkpoint(folder, result.params, config, info)
            log.scalars(gen, {"fit/train_loss": result.train_loss[result.best_epoch],
                              "fit/held_out_loss": result.held_out_loss[result.best_epoch], "fit/tables": len(y)})
            print(f"generation {gen}: fitted on {len(y)} tables of {len(games)} games, held-out loss "
                  f"{result.held_out_loss[result.best_epoch]:.4f}", file=sys.stderr, flush=True)
        _curve_point(out, gen, PlayerSpec(str(folder), label=f"gen_{gen:03d}"), config, log)
        if any(g["generation"] == gen for g in best["gates"]):
            continue
        best_spec = _spec(_folder(out, best["generation"]), config, f"gen_{best['generation']:03d}")
        test = Sprt.from_text(config.gate_elo)
        gate = _match(PlayerSpec(str(folder), label=f"gen_{gen:03d}"), best_spec, config.gate_games,
                      derive_seed(config.seed, 4000, gen), out / "gates" / f"gen_{gen:03d}", config, sprt=test)
        status = gate.sprt
        accepted = status.decision == "H1" or (status.decision is None and status.llr > 0)
        best["gates"].append({"generation": gen, "against": best["generation"], "games": len(gate.records),
                              "score": round(gate.win_rate, 4), "llr": round(status.llr, 3),
                              "decision": status.decision, "accepted": accepted})
        if accepted:
            best["generation"] = gen
        best_file.write_text(json.dumps(best, indent=1))
        log.scalars(gen, {"gate/score": gate.win_rate, "gate/llr": status.llr, "gate/best": best["generation"]})
        print(f"gate {gen} vs gen_{best['gates'][-1]['against']:03d}: {100 * gate.win_rate:.1f} % of "
              f"{len(gate.records)}, llr {status.llr:.2f} ({status.decision or 'undecided'}): "
              f"best is gen_{best['generation']:03d}", file=sys.stderr, flush=True)
    (out / "cost.json").write_text(json.dumps(cost(out), indent=1))
    return best


def cost(out: str | Path) -> dict[str, Any]:
    """The run's CPU seconds as recorded: self-play games (each in its worker), fits,
    and the curve's and gates' games (each in its worker); ``*_without_cpu`` counts
    what was run before its CPU time was recorded."""
    out = Path(out)
    selfplay_s, missing_games, n_games = 0.0, 0, 0
    for path in sorted((out / "data").glob("gen_*.jsonl")):
        for g in read_games(path):
            n_games += 1
            if "cpu_s" in g:
                selfplay_s += float(g["cpu_s"])
            else:
                missing_games += 1
    fit_s, missing_fits = 0.0, 0
    for path in sorted(out.glob("gen_*/fit.json")):
        info = json.loads(path.read_text())
        if "fit_cpu_s" in info:
            fit_s += float(info["fit_cpu_s"])
        else:
            missing_fits += 1
    match_s = {"curve": 0.0, "gates": 0.0}
    for kind in match_s:
        for path in sorted((out / kind).glob("*/games.jsonl")):
            for line in path.read_text().splitlines():
                if line.strip():
                    match_s[kind] += float(json.loads(line).get("meta", {}).get("timing", {}).get("cpu_s", 0.0))
    total = selfplay_s + fit_s + sum(match_s.values())
    return {"selfplay_cpu_s": round(selfplay_s, 1), "selfplay_games": n_games,
            "selfplay_games_without_cpu": missing_games, "fit_cpu_s": round(fit_s, 1), "fits_without_cpu": missing_fits,
            "curve_cpu_s": round(match_s["curve"], 1), "gates_cpu_s": round(match_s["gates"], 1),
            "total_cpu_h": round(total / 3600, 3)}


# -- command line ------------------------------------------------------------------------
def plot_curves(out: Path, folders: Sequence[Path], reference: str) -> Path:
    """The seeds' curves (win rate against the reference by generation: mean and the
    lowest-to-highest band) as ``out/curves.png`` and ``out/curves.csv``."""
    curves = []
    for f in folders:
        rows = [r.split(",") for r in (f / CURVE_FILE).read_text().splitlines()[1:] if r.strip()]
        curves.append({int(r[0]): float(r[1]) for r in rows})
    gens = sorted(set().union(*curves))
    rates = np.array([[c.get(g, np.nan) for g in gens] for c in curves])
    return plot_band(np.array(gens), rates, [p.name for p in folders], out / "curves.png", x_column="generation",
                     mean_column="mean", xlabel="generation", ylabel=f"win rate against {reference} (%)",
                     title="Expert iteration: the learned value's games against a fixed player", legend="lower right")


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m training.expert", description=__doc__.split("\n\n")[0])
    for f in attrs.fields(ExpertConfig):
        p.add_argument("--" + f.name.replace("_", "-"), dest=f.name, type=type(f.default), default=None,
                       help=f"{f.metadata['help']} (default {f.default})")
    p.add_argument("--out", default="runs/expert", help="the run folder (default runs/expert)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out with its stored settings")
    p.add_argument("--seeds", default=None, help="comma-separated seeds: one run each in OUT/seed_<s>, and the "
                                                 "curves' plot")
    return p


def config_of(args: argparse.Namespace, out: Path) -> ExpertConfig:
    """The stored configuration under ``--resume`` with the options given over it; else
    the command line's."""
    given = {f.name: getattr(args, f.name) for f in attrs.fields(ExpertConfig) if getattr(args, f.name) is not None}
    base = {}
    if args.resume and (out / CONFIG_FILE).is_file():
        base = json.loads((out / CONFIG_FILE).read_text())
    return ExpertConfig(**{**base, **given})


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    out = Path(args.out)
    try:
        seeds = parse_seeds(args.seeds)
        runs = [(seed_folder(out, s), s) for s in seeds] or [(out, None)]
        plans = []
        for folder, s in runs:
            c = config_of(args, folder)
            # under --seeds, a seed's folder that holds no run yet starts fresh on --resume
            resume = args.resume and (s is None or (folder / CONFIG_FILE).is_file())
            plans.append((folder, c if s is None else attrs.evolve(c, seed=s), resume))
        for folder, c, resume in plans:
            check_folder(folder, c, resume)
    except (ValueError, TypeError, OSError) as e:
        print(f"training.expert: {e}", file=sys.stderr)
        return 2
    with first_only():
        try:
            for folder, c, resume in plans:
                best = run(folder, c, resume=resume)
                print(f"{folder}: best is gen_{best['generation']:03d}", flush=True)
        except KeyboardInterrupt:
            print("training.expert: interrupted; the same command with --resume continues", file=sys.stderr)
            return 130
    if seeds:
        print(f"curves: {plot_curves(out, [f for f, _, _ in plans], plans[0][1].reference)}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
