"""Summaries next to the records (``summary.md``, ``summary.json``, ``winrate.png``) and
the tables ``pool-arena report`` prints, all recomputed from the records alone."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from evaluation import records as rec_io

SUMMARY_MD = "summary.md"
SUMMARY_JSON = "summary.json"
PLOT = "winrate.png"


def _noise_text(noise: Any) -> str:
    if noise is True:
        return "noise on (Table I)"
    if noise in (False, None, 0):
        return "noise off"
    return f"noise {noise!r}"


def match_markdown(result: Any, *, title: bool = True, plot: str | None = None) -> str:
    """A :class:`evaluation.match.MatchResult` as Markdown."""
    c = result.config
    lines = []
    if title:
        lines += [f"# Match: {c.labels[0]} vs {c.labels[1]}", ""]
    timeout = "none" if not c.decision_timeout else f"{c.decision_timeout:g} s"
    specs = " ".join(p.spec for p in c.players)
    lines += [
        f"Seed {c.seed}; {len(result.records)} of {c.games} games recorded; {_noise_text(c.noise)}; "
        f"rules {c.rules}; decision time limit {timeout}.",
        "",
        f"Resume or reproduce: `pool-arena match {specs} --games {c.games} --seed {c.seed} --out DIR`",
        "",
        result.stats.to_markdown(),
    ]
    if plot:
        lines += [f"![win rate vs games]({plot})", ""]
    return "\n".join(lines)


def write_match_summary(out: Path, result: Any) -> None:
    """Write ``summary.md``, ``summary.json`` and ``winrate.png`` into ``out``."""
    from evaluation.plot import plot_curve

    c = result.config
    has_plot = plot_curve(result.stats.curve, out / PLOT, label=c.labels[0], opponent=c.labels[1])
    (out / SUMMARY_MD).write_text(match_markdown(result, plot=PLOT if has_plot else None), encoding="utf-8")
    rec_io.write_json(out / SUMMARY_JSON, {"config": c.to_dict(), "complete": result.complete,
                                           "stats": result.stats.to_dict()})


def load_match(out: str | Path) -> Any:
    """The :class:`evaluation.match.MatchResult` recorded in a match directory."""
    from evaluation.match import CONFIG, MatchConfig, MatchResult
    from evaluation.stats import MatchStats

    out = Path(out)
    config = MatchConfig.from_dict(json.loads((out / CONFIG).read_text()))
    done = rec_io.unique_by_game(rec_io.read_records(out / rec_io.RECORDS))
    recs = [done[i] for i in sorted(done) if i < config.games]
    return MatchResult(config, recs, MatchStats.from_records(recs, config.labels), out)


def report_text(path: str | Path) -> str:
    """The tables for a match or league directory, recomputed from its records."""
    from evaluation.league import LEAGUE_CONFIG, league_markdown, load_league
    from evaluation.match import CONFIG

    path = Path(path)
    if (path / LEAGUE_CONFIG).exists():
        return league_markdown(load_league(path))
    if (path / CONFIG).exists():
        return match_markdown(load_match(path))
    raise FileNotFoundError(f"{path}: no {CONFIG} or {LEAGUE_CONFIG} (not a pool-arena results directory)")
