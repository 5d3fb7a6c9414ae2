"""``pool-arena``: games, matches, leagues, reports and replays from the command line.

    pool-arena play --seed 7              # NewAgent vs BasicAgentPro, one game shot by shot
    pool-arena play --random              # the same with two random players (seconds)
    pool-arena match new basic --games 120 --workers 2 --seed 7 --out runs/new-basic
    pool-arena match champion basic_pro --sprt 0,100 --games 400   # stop once decided
    pool-arena league new basic basic_pro random --games 40 --out runs/four
    pool-arena league mine=my_player:Cls --out runs/four   # a player joins: only its pairs, the stored settings
    pool-arena report runs/new-basic      # the tables again, from the records
    pool-arena report runs/new-basic --html   # an HTML report: runs/report/runs/new-basic/report.html
    pool-arena replay runs/new-basic --game 3     # runs/game3.html
    pool-arena migrate runs/new-basic     # a folder of an older pool_marl, in the current format
    pool-arena verify runs/new-basic      # replay every recorded game and check its record
    pool-arena render --seed 7            # runs/table.png: the table after a seeded break
    pool-arena screenshot runs/game3.html runs/game3.png --shot 2   # a replay page in headless chromium

Re-running a ``match`` or ``league`` command on the same ``--out`` resumes it. Every
setting is checked before anything is written; a wrong one (or a folder that cannot
take the run) is one line on stderr and exit code 2. Ctrl-C: exit code 130, the
finished games kept (see :mod:`evaluation.interrupt`).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import time
from pathlib import Path
from typing import Any

from evaluation.config import PlayerSpec, folder_kind, load_config, unique_labels
from evaluation.game import SEATS, PlayerFailure, play_game
from evaluation.interrupt import Interrupted, first_only
from evaluation.league import run_league
from evaluation.match import play_match
from evaluation.migrate import migrate
from evaluation.records import read_records, unique_by_game
from evaluation.remote import RemotePlayer
from evaluation.report import league_markdown, match_markdown, report_text
from evaluation.runner import BACKENDS, Runner
from evaluation.sandbox import MODES, Isolation
from evaluation.settings import GameSettings, add_settings_options
from evaluation.sprt import Sprt
from evaluation.verify import verify_folder
from pool_marl.config import GameConfig, add_game_options
from pool_marl.render.opening import STRAIGHT_BREAK, table_after
from pool_marl.rules import ShotOutcome
from pool_marl.text import describe_shot


def _seed(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        v = -1
    if v < 0:
        raise argparse.ArgumentTypeError(f"a non-negative integer, got {text!r}")
    return v


def _player(text: str) -> PlayerSpec:
    try:
        return PlayerSpec.from_text(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


PLAYERS_HELP = ("registry names (random, basic, basic_pro, new, champion, champion-no-safety ...), module:Class, "
                "a player directory or exec:COMMAND; LABEL=PLAYER names one in records and tables "
                "(e.g. gen_002=runs/selfplay/gen_002)")
GAMES = {"match": 120, "league": 40}
"""``--games`` of a new run (a resumed one keeps its stored number)."""


def _common(p: argparse.ArgumentParser, games: int, out: str) -> None:
    p.add_argument("--games", type=int, default=None,
                   help=f"games (per pair), a multiple of 4 (default {games}, or the stored run's when resuming)")
    p.add_argument("--workers", type=int, default=None, help="parallel games (default: the cores this process may use)")
    p.add_argument("--seed", type=_seed, default=None,
                   help="match seed (default: the stored one when resuming, else a fresh one)")
    p.add_argument("--out", default=out, help=f"output directory (default {out})")
    p.add_argument("--backend", choices=BACKENDS, default=None,
                   help="process (default: games in guarded worker processes, --workers 1 included), "
                        "ray (needs the ray extra) or serial (in this process, unguarded: for debugging)")
    p.add_argument("--ray-address", default=None, help="Ray cluster address (default: $RAY_ADDRESS or local)")
    add_settings_options(p, unset_left_out=True)  # a resumed run's stored settings are its defaults
    p.add_argument("--isolation", choices=MODES, default=os.environ.get("POOL_ARENA_ISOLATION") or "auto",
                   help="where players run ($POOL_ARENA_ISOLATION sets the default): "
                        "auto (default: each in a process of its own behind the engine protocol, "
                        "in its own PID/network/mount namespaces where the system allows), namespaces (required), "
                        "process (own process only) or none (Python players in the referee's process: "
                        "trust them; exec: players still run apart)")
    p.add_argument("--player-memory", type=int, default=None, metavar="MB",
                   help="address-space cap of each player process in MB (default: none)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar / progress lines")


class _UsageError(ValueError):
    """A command line argparse refused (reported as one line, exit code 2)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        raise _UsageError(f"{message} (see `{self.prog} --help`)")


def _parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="pool-arena", description="Matches and leagues between pool_marl players.")
    sub = ap.add_subparsers(dest="command", required=True)
    pl = sub.add_parser("play", help="play one game in this process and print it shot by shot")
    pl.add_argument("players", nargs="*", type=_player, default=list(PLAY_DEFAULT),
                    help=f"two players (default: {' '.join(PLAY_DEFAULT)}, NewAgent vs BasicAgentPro)")
    pl.add_argument("--random", action="store_true", help="two random players instead (a game in seconds)")
    pl.add_argument("--seed", type=_seed, default=7, help="game seed: rack, noise, players (default 7)")
    pl.add_argument("--group", choices=["solid", "stripe"], default="solid", help="the breaker's group")
    add_game_options(pl)
    m = sub.add_parser("match", help="play (or resume) a match between two players")
    m.add_argument("players", nargs=2, type=_player, help=PLAYERS_HELP)
    _common(m, GAMES["match"], "runs/match")
    m.add_argument("--sprt", default=None, metavar="ELO0,ELO1",
                   help="sequential test of the first player being ELO0 (H0) or ELO1 (H1) Elo stronger: the match "
                        "stops starting games once it is decided (--games is then the most it plays); a negative "
                        "ELO0 needs the = form: --sprt=-100,0")
    m.add_argument("--alpha", type=float, default=0.05, help="with --sprt: the rate of accepting H1 under H0 (0.05)")
    m.add_argument("--beta", type=float, default=0.05, help="with --sprt: the rate of accepting H0 under H1 (0.05)")
    lg = sub.add_parser("league", help="play (or resume) a round robin of several players")
    lg.add_argument("players", nargs="+", type=_player,
                    help="two or more players, named as for match; with --out holding a league, the players "
                         "it does not hold join it (it keeps its own, which may be left out): only their pairs "
                         "are played")
    _common(lg, GAMES["league"], "runs/league")
    r = sub.add_parser("report", help="print the tables of a match or league directory")
    r.add_argument("results", help="a match or league output directory")
    r.add_argument("--html", action="store_true", help="also write an HTML report, a replay page per game beside it")
    r.add_argument("--out", default=None, metavar="PATH",
                   help=f"with --html: the report's file (default {REPORT_DEFAULT.format(results='RESULTS')}, "
                        "never inside RESULTS)")
    r.add_argument("--no-replays", action="store_true",
                   help="with --html: do not write a replay page for every game (faster)")
    rp = sub.add_parser("replay", help="write one recorded game as an HTML replay")
    rp.add_argument("records", help="a games.jsonl file or a match directory")
    rp.add_argument("--game", type=int, required=True, help="game index (meta.game)")
    rp.add_argument("--out", default=None, help="output HTML (default runs/game<K>.html)")
    mg = sub.add_parser("migrate", help="rewrite a results folder of an older pool_marl in the current format "
                                        "(each rewritten file kept as NAME.bak)")
    mg.add_argument("results", help="a match or league output directory")
    vf = sub.add_parser("verify", help="replay every recorded game from its seed and actions and check every "
                                       "shot and result against its record (exit code 1 if one differs)")
    vf.add_argument("results", help="a match or league output directory")
    rd = sub.add_parser("render", help="save the environment's top-down image of the table after a seeded break "
                                       "(and random shots) as a PNG")
    rd.add_argument("--seed", type=_seed, default=7, help="game seed: rack, noise, random shots (default 7)")
    rd.add_argument("--break", dest="strike", type=_strike, default=STRAIGHT_BREAK, metavar="V0,PHI,THETA,A,B",
                    help="the break shot (default: 8 m/s straight up the table)")
    rd.add_argument("--group", choices=["solid", "stripe"], default="stripe",
                    help="player_0's group (default stripe: the rack's apex ball is a stripe)")
    rd.add_argument("--shots", type=int, default=1, help="shots to play, the break included (default 1)")
    rd.add_argument("--out", default="runs/table.png", help="the PNG to write (default runs/table.png)")
    sc = sub.add_parser("screenshot", help="photograph a replay page (pool-arena replay) in headless chromium")
    sc.add_argument("html", help="a replay page (pool-arena replay ... --out game.html)")
    sc.add_argument("png", help="the PNG to write")
    sc.add_argument("--shot", type=int, default=1, help="the shot to show (1-based, default 1)")
    sc.add_argument("--at", type=float, default=0.5, help="how far through the shot, 0..1 (default 0.5)")
    return ap


def _strike(text: str) -> tuple[float, ...]:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        values = ()
    if len(values) != 5:
        raise argparse.ArgumentTypeError(f"five numbers V0,PHI,THETA,A,B, got {text!r}")
    return values


def _lazy(module: str, attr: str, what: str) -> Any:
    try:
        mod = importlib.import_module(module)
    except ModuleNotFoundError as e:
        if e.name and module.startswith(e.name):
            raise SystemExit(f"pool-arena: {what} needs {module}, which is not in this installation") from None
        raise
    if not hasattr(mod, attr):
        raise SystemExit(f"pool-arena: {what} needs {module}.{attr}, which is not in this installation")
    return getattr(mod, attr)


def _run_options(args: argparse.Namespace) -> dict[str, Any]:
    """What ``play_match`` / ``run_league`` take besides the players; every check here
    or in their own :func:`evaluation.config.prepare` runs before anything is written.
    Options left out take the stored run's values when ``--out`` holds one (as ``--seed``
    does), else their defaults."""
    stored = load_config(args.out, args.command) if folder_kind(args.out) == args.command else None
    settings = GameSettings.from_args(args, None if stored is None else stored.settings)
    games = args.games if args.games is not None else GAMES[args.command] if stored is None else stored.games
    isolation = Isolation(args.isolation, memory_mb=args.player_memory)
    isolation.check()
    runner = Runner(workers=args.workers, backend=args.backend or "process", ray_address=args.ray_address,
                    isolation=isolation)
    return dict(games=games, seed=args.seed, out=args.out, settings=settings, runner=runner,
                progress=not args.no_progress)


def main(argv: list[str] | None = None) -> int:
    with first_only(exiting=True):
        # Like `python -m`, find a researcher's `module:Class` player in the current folder
        # (worker processes inherit sys.path).
        if os.getcwd() not in sys.path:
            sys.path.insert(0, os.getcwd())
        try:
            return _run(_parser().parse_args(argv))
        except Interrupted as e:
            where = f" in {e.out}/" if e.out is not None else ""
            print(f"\ninterrupted: {e.kept} finished games are kept{where}; run the same command again to resume",
                  file=sys.stderr)
            return 130
        except KeyboardInterrupt:
            print("\ninterrupted", file=sys.stderr)
            return 130
        except (ValueError, OSError) as e:  # the user's input or folder: one line, no traceback
            print(f"pool-arena: {e}", file=sys.stderr)
            return 2


PLAY_DEFAULT = ("new", "basic_pro")
REPLAY_DEFAULT = "runs/game{game}.html"
"""Where ``replay`` writes without ``--out`` (under the ignored ``runs/``)."""
REPORT_DEFAULT = "runs/report/{results}/report.html"
"""Where ``report --html`` writes without ``--out``: under the ignored ``runs/``, never
into the results folder (which may be a tracked one), a folder of its own for each
results folder (its replay pages sit beside it)."""


def report_default(results: str) -> str:
    """:data:`REPORT_DEFAULT` for the results folder ``results`` (as given; an absolute
    path by its parts below the root)."""
    parts = [p for p in Path(os.path.normpath(results)).parts if p not in (os.sep, "..", ".")]
    return REPORT_DEFAULT.format(results="/".join(parts or ["results"]))


def _local(spec: PlayerSpec, seat: int, settings: GameSettings) -> Any:
    """A player of ``play``: built in this process, or an ``exec:`` player's process."""
    if not spec.is_exec:
        return spec.build(settings.game.rules_name)
    player = RemotePlayer(spec.command(), seat, settings, Isolation("auto"), spec.label)
    try:
        player.start()
    except PlayerFailure as e:
        player.close()
        raise ValueError(f"players: {spec.label!r} did not start: {e.reason}") from None
    return player


def _play(args: argparse.Namespace) -> int:
    """One game in this process, printed shot by shot as it is played."""
    players = ["random", "random"] if args.random else args.players
    if len(players) != 2:
        raise ValueError(f"players: a game has two players, got {len(players)}")
    settings = GameSettings(GameConfig.from_args(args), decision_timeout=None)
    specs = unique_labels([PlayerSpec.of(p) for p in players])
    policies = tuple(_local(p, seat, settings) for seat, p in enumerate(specs))
    labels = {seat: p.label for seat, p in zip(SEATS, specs)}
    other = "stripe" if args.group == "solid" else "solid"
    print(f"8-ball, {settings.game.rules_name} rules, seed {args.seed}: {labels[SEATS[0]]} ({SEATS[0]}, {args.group}s, breaks) "
          f"vs {labels[SEATS[1]]} ({SEATS[1]}, {other}s)", flush=True)
    t0 = time.perf_counter()

    def show(o: ShotOutcome, seconds: float) -> None:
        print(f"{describe_shot(o)}  [{labels[SEATS[o.shooter]]}, {seconds:.2f} s]", flush=True)

    try:
        r = play_game(policies, args.seed, settings, group=args.group, names=tuple(labels.values()), on_shot=show)
    finally:
        for p in policies:
            if isinstance(p, RemotePlayer):
                p.close()
    winner = "draw" if r.winner is None else f"{labels[r.winner]} ({r.winner}) wins"
    why = f"; {r.forfeit.seat} forfeited: {r.forfeit.reason}" if r.forfeit else ""
    print(f"result: {winner} ({r.end}) after {len(r.shots)} shots, {time.perf_counter() - t0:.1f} s{why}")
    return 0


def _render(args: argparse.Namespace) -> int:
    """The table after a seeded break as a PNG."""
    if args.shots < 1:
        raise ValueError(f"render: --shots counts the break, at least 1, got {args.shots}")
    image = _lazy("PIL.Image", "fromarray", "render")
    frame, state = table_after(args.seed, strike=args.strike, group=args.group, shots=args.shots)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    image(frame).save(out)
    print(f"table: {out} after {state.shot_count} shots")
    return 0


def _run(args: argparse.Namespace) -> int:
    if args.command == "play":
        return _play(args)
    if args.command == "match":
        if args.sprt is None and (args.alpha, args.beta) != (0.05, 0.05):
            raise ValueError("--alpha / --beta: they set the error rates of --sprt, which is not given")
        sprt = None if args.sprt is None else Sprt.from_text(args.sprt, args.alpha, args.beta)
        result = play_match(*args.players, **_run_options(args), sprt=sprt)
        print(match_markdown(result))
        print(f"records: {Path(args.out) / 'games.jsonl'}; summary: {Path(args.out) / 'summary.md'}, "
              f"summary.json, winrate.png")
        return 0
    if args.command == "league":
        result = run_league(args.players, **_run_options(args))
        print(league_markdown(result))
        print(f"league: {args.out}/summary.md, summary.json; one match directory per pair")
        return 0
    if args.command == "report":
        if args.out is not None and not args.html:
            raise ValueError("--out: it names the HTML report's file, which only --html writes")
        print(report_text(args.results))
        if args.html:
            write = _lazy("evaluation.html_report", "write_html_report", "report --html")
            path = args.out or report_default(args.results)
            write(args.results, path, replays=not args.no_replays)
            print(f"html report: {path}")
        return 0
    if args.command == "replay":
        games = unique_by_game(read_records(args.records))
        if args.game not in games:
            raise ValueError(f"{args.records}: no game {args.game} (recorded: {sorted(games)[:10]}...)")
        write = _lazy("pool_marl.replay", "write_replay_html", "replay")
        path = args.out or REPLAY_DEFAULT.format(game=args.game)
        write(games[args.game], path)
        print(f"replay: {path}")
        return 0
    if args.command == "migrate":
        changed = migrate(args.results)
        print("\n".join(f"migrated: {p} (the old one: {p.name}.bak)" for p in changed)
              or f"{args.results}: already in the current format")
        return 0
    if args.command == "render":
        return _render(args)
    if args.command == "screenshot":
        if not Path(args.html).is_file():
            raise ValueError(f"screenshot: {args.html} is not a file (write one with pool-arena replay)")
        if not 0.0 <= args.at <= 1.0 or args.shot < 1:
            raise ValueError(f"screenshot: --shot is 1-based and --at lies in 0..1, got {args.shot}, {args.at}")
        shoot = _lazy("pool_marl.replay.screenshot", "screenshot", "screenshot")
        print(f"screenshot: {shoot(args.html, args.png, shot=args.shot, at=args.at)}")
        return 0
    if args.command == "verify":
        verdict = verify_folder(args.results)
        for d in verdict.differences:
            print(d)
        print(verdict.summary())
        return 0 if verdict.ok else 1
    raise AssertionError(args.command)


if __name__ == "__main__":
    sys.exit(main())
