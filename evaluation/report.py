"""Summaries next to the records (``summary.md``, ``summary.json``, ``winrate.png``; a
league's ``ratings.png``) and
the tables ``pool-arena report`` prints, all recomputed from the records alone."""

from __future__ import annotations

import shlex
from pathlib import Path

from evaluation import records as rec_io
from evaluation.config import LEAGUE_CONFIG, MATCH_CONFIG, folder_kind
from evaluation.markdown import match_tables, md_code, md_text
from evaluation.plot import plot_curve, plot_ratings
from evaluation.results import LeagueResult, MatchResult, load_league, load_match
from pool_marl.noise import NoiseModel, noise_text
from pool_marl.records import SCHEMA_VERSION

SUMMARY_MD = "summary.md"
SUMMARY_JSON = "summary.json"
PLOT = "winrate.png"
RATINGS_PLOT = "ratings.png"


def noise_words(noise: NoiseModel | None) -> str:
    """The noise in words: on (Table I), off, or what :func:`noise_text` writes."""
    if noise is None:
        return "noise off"
    return "noise on (Table I)" if noise == NoiseModel() else f"noise {noise_text(noise)}"


def reproduce_command(result: MatchResult) -> str | None:
    """The command that resumes the match into its folder, or plays it again into
    another (``DIR``): the stored config's own options; None if the command line cannot
    name its players."""
    argv = result.config.command()
    if argv is None:
        return None
    if result.sprt is not None:
        t = result.sprt.test
        argv += [f"--sprt={t.elo0!r},{t.elo1!r}", "--alpha", repr(t.alpha), "--beta", repr(t.beta)]
    return shlex.join(["pool-arena", *argv, "--out", "DIR"])


def reproduce_line(result: MatchResult) -> str:
    command = reproduce_command(result)
    if command is None:
        return "Resume or reproduce: from Python (the players have parameters or are objects)."
    return "Resume or reproduce: " + md_code(command)


def match_markdown(result: MatchResult, *, title: bool = True, plot: str | None = None) -> str:
    """A match result as Markdown."""
    c = result.config
    s = c.settings
    lines = []
    if title:
        lines += [f"# Match: {md_text(c.labels[0])} vs {md_text(c.labels[1])}", ""]
    timeout = "none" if not s.decision_timeout else f"{s.decision_timeout:g} s"
    lines += [
        f"Seed {c.seed}; {len(result.records)} of {c.games} games recorded; {noise_words(s.game.noise)}; "
        f"rules {md_text(s.game.rules_name)}; decision time limit {timeout}"
        f"{'' if s.time_per_game is None else f', {s.time_per_game:g} s of decisions a game'}.",
        "",
        *([] if result.sprt is None else [f"{result.sprt}.", ""]),
        reproduce_line(result),
        "",
        match_tables(result.stats),
    ]
    if plot:
        lines += [f"![win rate vs games]({plot})", ""]
    return "\n".join(lines)


def write_match_summary(out: Path, result: MatchResult) -> None:
    """Write ``summary.md``, ``summary.json`` and ``winrate.png`` into ``out``."""
    c = result.config
    has_plot = plot_curve(result.stats.curve, out / PLOT, label=c.labels[0], opponent=c.labels[1])
    (out / SUMMARY_MD).write_text(match_markdown(result, plot=PLOT if has_plot else None), encoding="utf-8")
    rec_io.write_json(out / SUMMARY_JSON, {"schema_version": SCHEMA_VERSION, "config": c.to_dict(),
                                           "complete": result.complete, "stats": result.stats.to_dict(),
                                           **({} if result.sprt is None else {"sprt": result.sprt.to_dict()})})


def league_markdown(result: LeagueResult, *, plot: str | None = None) -> str:
    """Ratings, head-to-head matrix and per-pair results in Markdown (``plot``: the
    ratings image to show under the table)."""
    c = result.config
    n = sum(len(m.records) for m in result.matches.values())
    lines = [f"# League: {', '.join(map(md_text, c.labels))}", "",
             f"Seed {c.seed}; {c.games} games per pair, {n} of {c.games * len(c.pairs())} recorded.", "",
             "Bradley-Terry ratings (Elo scale, mean 0, 95% interval):", "",
             "| rank | player | rating | 95% interval | games | wins | draws | losses | win rate |",
             "|---|---|---|---|---|---|---|---|---|"]
    for rank, r in enumerate(result.ratings, 1):
        t = r.tally
        wr = "-" if not t.games else f"{100 * t.win_rate:.1f}%"
        lines.append(f"| {rank} | {md_text(r.label)} | {r.rating:+.0f} | {r.lo:+.0f} .. {r.hi:+.0f} | {t.games} | "
                     f"{t.wins} | {t.draws} | {t.losses} | {wr} |")
    if plot:
        lines += ["", f"![ratings with 95% intervals]({plot})"]
    lines += ["", "Head to head (row's win rate against column):", "",
              "| | " + " | ".join(map(md_text, c.labels)) + " |", "|---|" + "---|" * len(c.labels)]
    for i, lab in enumerate(c.labels):
        cells = ["-" if v is None else f"{100 * v:.1f}%" for v in result.head_to_head[i]]
        lines.append(f"| {md_text(lab)} | " + " | ".join(cells) + " |")
    for (i, j), m in result.matches.items():
        pair = f"## {md_text(c.labels[i])} vs {md_text(c.labels[j])} ({md_code(c.pair_dir(i, j) + '/')})"
        lines += ["", pair, "", match_tables(m.stats)]
    return "\n".join(lines)


def write_league_summary(out: Path, result: LeagueResult) -> None:
    """Write every pair's match summary and the league's ``summary.md``,
    ``summary.json`` and ``ratings.png``."""
    for (i, j), m in result.matches.items():
        write_match_summary(out / result.config.pair_dir(i, j), m)
    has_plot = plot_ratings(result.ratings, out / RATINGS_PLOT, title=f"League: {', '.join(result.config.labels)}")
    (out / SUMMARY_MD).write_text(league_markdown(result, plot=RATINGS_PLOT if has_plot else None), encoding="utf-8")
    rec_io.write_json(out / SUMMARY_JSON, {"schema_version": SCHEMA_VERSION, **result.to_dict()})


def report_text(path: str | Path) -> str:
    """The tables for a match or league folder, recomputed from its records."""
    kind = folder_kind(path)
    if kind == "league":
        return league_markdown(load_league(path))
    if kind == "match":
        return match_markdown(load_match(path))
    raise FileNotFoundError(f"{path}: no {MATCH_CONFIG} or {LEAGUE_CONFIG} (not a pool-arena results folder)")
