"""An HTML report of a match or league directory, each game linked to its replay page.

``pool-arena report RESULTS --html`` calls :func:`write_html_report`. Every number comes
from :mod:`evaluation.stats` / :mod:`evaluation.league` as recomputed from the records
(:func:`evaluation.results.load_match`, :func:`evaluation.results.load_league`); this
module only lays them out. The replay pages (:func:`pool_marl.replay.write_replay_html`)
go next to the report, in ``replays/``; one already written and newer than its records
is kept.
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from pathlib import Path
from typing import Any
from urllib.parse import quote

from evaluation import records as rec_io
from evaluation.config import folder_kind
from evaluation.report import noise_words, reproduce_command
from evaluation.results import load_league, load_match
from evaluation.markdown import game_time_cell
from evaluation.stats import Tally
from pool_marl.replay import write_replay_html
from pool_marl.table_state import SEATS

REPLAYS = "replays"

CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 24px auto; max-width: 1100px;
       padding: 0 16px; color: #1b1b1b; background: #fbfbf8; }
h1 { font-size: 1.5rem; } h2 { font-size: 1.2rem; margin-top: 2em; border-bottom: 1px solid #ccc; }
h3 { font-size: 1rem; margin-top: 1.4em; }
table { border-collapse: collapse; margin: 6px 0 12px; font-size: 0.85rem; background: #fff; }
th, td { border: 1px solid #d6d6d0; padding: 3px 8px; text-align: right; font-variant-numeric: tabular-nums; }
th { background: #ecece6; } td.l, th.l { text-align: left; }
p.meta { color: #444; font-size: 0.9rem; } code { font-size: 0.85em; }
details summary { cursor: pointer; margin: 8px 0; }
svg text { font-family: inherit; font-size: 11px; fill: #333; }
"""


def _e(x: Any) -> str:
    return html.escape(str(x))


def _pct(x: float | None) -> str:
    return "-" if x is None or x != x else f"{100 * x:.1f}%"


def _table(head: Sequence[str], rows: Sequence[Sequence[Any]], left: int = 1) -> str:
    """An HTML table; the first ``left`` columns are left-aligned; cells are escaped
    unless given as ``("html", markup)``."""

    def cell(tag: str, k: int, v: Any) -> str:
        cls = ' class="l"' if k < left else ""
        body = v[1] if isinstance(v, tuple) and v and v[0] == "html" else _e(v)
        return f"<{tag}{cls}>{body}</{tag}>"

    out = ["<table><thead><tr>", *(cell("th", k, h) for k, h in enumerate(head)), "</tr></thead><tbody>"]
    for r in rows:
        out += ["<tr>", *(cell("td", k, v) for k, v in enumerate(r)), "</tr>"]
    out.append("</tbody></table>")
    return "".join(out)


def _rate(t: Tally) -> str:
    """``"62.5% [40.9-80.0] (5-0-3)"``: win rate, Wilson 95 % interval, W-D-L."""
    if not t.games:
        return "-"
    lo, hi = t.interval
    return f"{_pct(t.win_rate)} [{100 * lo:.1f}-{100 * hi:.1f}] ({t.wins}-{t.draws}-{t.losses})"


def winrate_svg(curve: Sequence[Sequence[float]], label: str, opponent: str,
                width: int = 640, height: int = 280) -> str:
    """The running win rate of ``label`` (rows ``(games, rate, lo, hi)``) with its 95 %
    interval as an inline SVG."""
    if not curve:
        return "<p>No games yet.</p>"
    ml, mr, mt, mb = 44, 12, 22, 34
    n_max = max(2, int(curve[-1][0]))
    pw, ph = width - ml - mr, height - mt - mb

    def x(n: float) -> float:
        return ml + pw * (n - 1) / (n_max - 1)

    def y(v: float) -> float:
        return mt + ph * (1 - v)

    band = [f"{x(c[0]):.1f},{y(c[3]):.1f}" for c in curve] + [f"{x(c[0]):.1f},{y(c[2]):.1f}" for c in reversed(curve)]
    line = " ".join(f"{x(c[0]):.1f},{y(c[1]):.1f}" for c in curve)
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
             f'viewBox="0 0 {width} {height}" role="img" aria-label="win rate over games">',
             f'<rect x="{ml}" y="{mt}" width="{pw}" height="{ph}" fill="#fff" stroke="#bbb"/>']
    for v in (0, 0.25, 0.5, 0.75, 1):
        parts.append(f'<line x1="{ml}" x2="{ml + pw}" y1="{y(v):.1f}" y2="{y(v):.1f}" stroke="#e4e4e4"/>'
                     f'<text x="{ml - 6}" y="{y(v) + 4:.1f}" text-anchor="end">{v:.2f}</text>')
    step = max(1, round(n_max / 8))
    for n in range(1, n_max + 1, step):
        parts.append(f'<text x="{x(n):.1f}" y="{mt + ph + 14}" text-anchor="middle">{n}</text>')
    parts += [
        f'<line x1="{ml}" x2="{ml + pw}" y1="{y(0.5):.1f}" y2="{y(0.5):.1f}" stroke="#888" stroke-dasharray="4 3"/>',
        f'<polygon points="{" ".join(band)}" fill="#1f6fb2" fill-opacity="0.18"/>',
        f'<polyline points="{line}" fill="none" stroke="#1f6fb2" stroke-width="2"/>',
        f'<text x="{ml + pw / 2}" y="{height - 4}" text-anchor="middle">games</text>',
        f'<text x="{ml}" y="{mt - 8}">{_e(label)} win rate vs {_e(opponent)} (draw = 1/2), '
        "shaded: 95% interval (Wilson)</text>",
        "</svg>",
    ]
    return "".join(parts)


def _replays(result: Any, out_dir: Path, report_dir: Path, enabled: bool) -> dict[int, str]:
    """Write (or keep) the replay page of every recorded game; game -> relative link."""
    if not enabled:
        return {}
    records_file = None if result.out is None else Path(result.out) / rec_io.RECORDS
    stamp = records_file.stat().st_mtime if records_file is not None and records_file.exists() else None
    links = {}
    for r in result.records:
        k = r.index
        page = out_dir / f"game{k}.html"
        if not (page.exists() and stamp is not None and page.stat().st_mtime >= stamp):
            write_replay_html(r, page, title=f"{r.players['player_0']} vs {r.players['player_1']}, game {k}")
        links[k] = quote(page.relative_to(report_dir).as_posix())  # league dirs hold '#'
    return links


def _match_section(result: Any, links: dict[int, str], *, heading: bool = True) -> str:
    """Tables, plot and game list of one match (under an ``h2`` naming the pair)."""
    c, st = result.config, result.stats
    a, b = st.agents
    command = reproduce_command(result)
    out = [f"<h2>{_e(c.labels[0])} vs {_e(c.labels[1])}</h2>"] if heading else []
    out += [f'<p class="meta">Seed {c.seed}; {len(result.records)} of {c.games} games recorded; '
           f"{_e(noise_words(c.settings.game.noise))}; rules {_e(c.settings.game.rules_name)}. "
           + ("Reproduce: from Python (the players have parameters or are objects)" if command is None
              else f"Reproduce: <code>{_e(command)}</code>") + "</p>"]
    rows = []
    for s in st.agents:
        o = s.overall
        lo, hi = o.interval
        rows.append([s.label, o.games, o.wins, o.draws, o.losses, f"{o.score:g}", _pct(o.win_rate),
                     f"{_pct(lo)} - {_pct(hi)}" if o.games else "-"])
    out.append(_table(["player", "games", "wins", "draws", "losses", "score", "win rate", "95% interval"], rows))
    out.append("<h3>Per seat and group</h3><p class=\"meta\">Win rate [95% interval] (wins-draws-losses); "
               "player_0 breaks.</p>")
    out.append(_table(["player", "as breaker", "as trailer", "as solids", "as stripes"],
                      [[s.label, _rate(s.as_breaker), _rate(s.as_trailer), _rate(s.as_solids),
                        _rate(s.as_stripes)] for s in st.agents]))
    out.append("<h3>Win rate over games</h3>" + winrate_svg(st.curve, a.label, b.label))
    sp = st.shots_per_game
    ends = ", ".join(f"{_e(k)} {v}" for k, v in st.ends.items()) or "-"
    spg = "" if not sp["n"] else (f" Shots per game: mean {sp['mean']:.1f}, median {sp['median']:g}, "
                                  f"min {sp['min']:g}, max {sp['max']:g}.")
    out.append(f"<h3>How games ended</h3><p class=\"meta\">{ends}.{_e(spg)}</p>")
    kinds = sorted(set(a.fouls) | set(b.fouls))
    frows = []
    for s in st.agents:
        d = s.decision_time
        frows.append([s.label, s.shots, *(s.fouls.get(k, 0) for k in kinds),
                      f"{100 * s.fouled_shots / s.shots:.0f}%" if s.shots else "-",
                      "-" if d["median"] is None else f"{d['median']:.3g}",
                      "-" if d["max"] is None else f"{d['max']:.3g}",
                      game_time_cell(s.game_time),
                      ", ".join(f"{k} {v}" for k, v in s.forfeits.items()) or "0"])
    out.append("<h3>Fouls and decision time</h3>")
    out.append(_table(["player", "shots", *kinds, "shots with a foul", "median decision (s)",
                       "max decision (s)", "decision time a game: median / 95th percentile / max (s)", "forfeits"], frows))
    grows = []
    for r in sorted(result.records, key=lambda r: r.index):
        k = r.index
        p = r.players
        winner = "draw" if r.winner is None else p[r.winner]
        link = ("html", f'<a href="{_e(links[k])}">replay</a>') if k in links else "-"
        grows.append([k, p[SEATS[0]], f"{p[SEATS[1]]}", r.groups[SEATS[0]], winner, r.end or "-",
                      len(r.shots), r.seed, link])
    out.append("<h3>Games</h3>")
    out.append(f"<details{' open' if len(grows) <= 40 else ''}><summary>All {len(grows)} games "
               "(each links to its replay)</summary>")
    out.append(_table(["game", "breaker (player_0)", "player_1", "breaker's group", "winner", "end", "shots",
                       "seed", "replay"], grows, left=9))
    out.append("</details>")
    return "\n".join(out)


def _league_body(result: Any, report_dir: Path, replays: bool) -> str:
    c = result.config
    n = sum(len(m.records) for m in result.matches.values())
    out = [f"<h1>League: {_e(', '.join(c.labels))}</h1>",
           f'<p class="meta">Seed {c.seed}; {c.games} games per pair, {n} of {c.games * len(c.pairs())} '
           "recorded. Ratings: Bradley-Terry on the Elo scale, mean 0, 95% interval.</p>"]
    rows = []
    for rank, r in enumerate(result.ratings, 1):
        t = r.tally
        rows.append([rank, r.label, f"{r.rating:+.0f}", f"{r.lo:+.0f} .. {r.hi:+.0f}", t.games, t.wins, t.draws,
                     t.losses, _pct(t.win_rate) if t.games else "-"])
    out.append(_table(["rank", "player", "rating", "95% interval", "games", "wins", "draws", "losses",
                       "win rate"], rows, left=2))
    out.append("<h2>Head to head</h2><p class=\"meta\">Row's win rate against column.</p>")
    h2h = []
    for i, lab in enumerate(c.labels):
        cells = []
        for v in result.head_to_head[i]:
            if v is None:
                cells.append("-")
            else:
                shade = f"hsl({120 * v:.0f}, 60%, 88%)"
                cells.append(("html", f'<span style="background:{shade};padding:0 4px">{_pct(v)}</span>'))
        h2h.append([lab, *cells])
    out.append(_table(["", *c.labels], h2h))
    for (i, j), m in result.matches.items():
        pair = c.pair_dir(i, j)
        links = _replays(m, report_dir / REPLAYS / pair, report_dir, replays)
        out.append(_match_section(m, links))
    return "\n".join(out)


def write_html_report(results_dir: str | Path, out_path: str | Path | None = None, *,
                      replays: bool = True) -> Path:
    """Write the HTML report of a match or league directory.

    Args:
        results_dir: a ``pool-arena match`` or ``league`` output directory.
        out_path: the report file (default ``results_dir/report.html``).
        replays: also write each game's replay page into ``replays/`` next to the
            report and link it (a page newer than its records is reused).

    Returns:
        The report's path.
    """
    results_dir = Path(results_dir)
    out = Path(out_path) if out_path else results_dir / "report.html"
    out.parent.mkdir(parents=True, exist_ok=True)
    report_dir = out.parent
    kind = folder_kind(results_dir)
    if kind == "league":
        result = load_league(results_dir)
        title = f"League: {', '.join(result.config.labels)}"
        body = _league_body(result, report_dir, replays)
    elif kind == "match":
        result = load_match(results_dir)
        title = f"Match: {' vs '.join(result.config.labels)}"
        links = _replays(result, report_dir / REPLAYS, report_dir, replays)
        body = f"<h1>{_e(title)}</h1>\n" + _match_section(result, links, heading=False)
    else:
        raise FileNotFoundError(f"{results_dir}: not a pool-arena match or league folder")
    page = (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{_e(title)}</title>'
            f"<style>{CSS}</style></head><body>\n{body}\n</body></html>\n")
    out.write_text(page, encoding="utf-8")
    return out
