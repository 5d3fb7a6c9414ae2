"""The HTML report lays out evaluation.stats' numbers and links every game's replay."""

from __future__ import annotations

import json
import re
from pathlib import Path
from urllib.parse import unquote

import pytest

from evaluation import GameSettings, Runner, play_match, run_league
from evaluation.html_report import write_html_report
from evaluation.markdown import tally_cell
from evaluation.results import load_league, load_match

from .conftest import SMALL
from pool_marl.config import GameConfig


def _replay_links(page: str, base: Path) -> list[Path]:
    return [base / unquote(h) for h in re.findall(r'<a href="([^"]+)">replay</a>', page)]


def _embedded(path: Path) -> dict:
    blob = re.search(r'id="replay-data">(.*?)</script>', path.read_text(), re.S).group(1)
    return json.loads(blob)


def test_match_report(tmp_path):
    out = tmp_path / "match"
    play_match("random", "random", games=4, seed=3, runner=Runner(backend="serial"), out=out, settings=GameSettings(GameConfig(layout=SMALL)))
    report = write_html_report(out)
    assert report == out / "report.html"
    page = report.read_text()
    st = load_match(out).stats
    for s in st.agents:  # the stats module's figures, as printed by the report
        o = s.overall
        lo, hi = o.interval
        assert f"{100 * o.win_rate:.1f}%" in page and f"{100 * lo:.1f}% - {100 * hi:.1f}%" in page
        assert tally_cell(s.as_breaker).split(" ")[0] in page
    assert "as breaker" in page and "as stripes" in page
    # the win-rate plot: one point per game
    pts = re.search(r'<polyline points="([^"]+)"', page).group(1).split()
    assert len(pts) == len(st.curve) == 4
    # every game links to its own replay, written next to the report
    links = _replay_links(page, report.parent)
    records = {r.index: r for r in load_match(out).records}
    assert len(links) == len(records) == 4
    for path in links:
        k = int(re.search(r"game(\d+)\.html$", path.name).group(1))
        assert len(_embedded(path)["shots"]) == len(records[k].shots)
    # a second report reuses the replay pages (newer than the records)
    stamps = [p.stat().st_mtime_ns for p in links]
    write_html_report(out)
    assert [p.stat().st_mtime_ns for p in links] == stamps


def test_league_report(tmp_path):
    out = tmp_path / "league"
    run_league(["random", "random"], games=4, seed=5, runner=Runner(backend="serial"), out=out, settings=GameSettings(GameConfig(layout=SMALL)))
    report = write_html_report(out, tmp_path / "site" / "index.html")
    page = report.read_text()
    res = load_league(out)
    for r in res.ratings:
        assert f"{r.rating:+.0f}" in page and f"{r.lo:+.0f} .. {r.hi:+.0f}" in page
    assert "Head to head" in page
    for i, row in enumerate(res.head_to_head):
        for v in row:
            if v is not None:
                assert f"{100 * v:.1f}%" in page
    links = _replay_links(page, report.parent)
    assert len(links) == 4 and all(p.exists() for p in links)
    assert all("random%231-vs-random%232" in h for h in re.findall(r'href="([^"]+)"', page))


def test_not_a_results_directory(tmp_path):
    with pytest.raises(FileNotFoundError):
        write_html_report(tmp_path)
