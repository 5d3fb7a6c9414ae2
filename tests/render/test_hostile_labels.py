"""Player labels are data: replay pages, the HTML report and ``summary.md`` show a
hostile label as text, and no script of its own ever runs (checked in headless chromium)."""

from __future__ import annotations

import copy
import json
import re

from evaluation import GameSettings, PlayerSpec, Runner, play_match
from evaluation.html_report import write_html_report
from evaluation.markdown import md_code, md_text
from pool_marl.config import GameConfig
from pool_marl.replay import replay_html, script_json, write_replay_html

from .conftest import SMALL
from .test_replay_browser import _browser_or_skip

HOSTILE = ("xss:{{DATA}}<img src=x onerror=alert(1)>", "</script><script>alert(1)</script><!--")


def _hostile(record: dict) -> dict:
    r = copy.deepcopy(record)
    r["players"] = dict(zip(("player_0", "player_1"), HOSTILE))
    return r


def test_script_json_cannot_leave_its_element():
    blob = script_json({"s": "</script><!-- & \u2028\u2029 {{DATA}}"})
    assert not re.search(r"[<>&\u2028\u2029]", blob)
    assert json.loads(blob) == {"s": "</script><!-- & \u2028\u2029 {{DATA}}"}


def test_replay_page_is_filled_in_one_pass(random_record):
    page = replay_html(_hostile(random_record))
    assert "<img" not in page and page.count("<script") == 2  # the data and the page script
    assert "xss:{{DATA}}&lt;img src=x onerror=alert(1)&gt;" in page  # the title, escaped, slot left as is
    blob = re.search(r'id="replay-data">(.*?)</script>', page, re.S).group(1)
    assert json.loads(blob)["game"]["players"]["player_1"] == HOSTILE[1]


def test_markdown_keeps_labels_text():
    assert md_text("a<b>&[x](y)|`z`\\\n") == "a\\<b\\>\\&\\[x\\](y)\\|\\`z\\`\\\\"
    assert md_text("basic_pro") == "basic_pro"
    assert md_code("x ``y`` z") == "```x ``y`` z```"


def _dialogs_and_text(page_path, selector):
    """Open ``page_path`` in chromium: the dialogs that fired, the ``<img>`` count and
    the text of ``selector`` once the page's own script ran."""
    fired: list[str] = []
    with _browser_or_skip()() as b:
        page = b.new_page()
        page.on("dialog", lambda d: (fired.append(d.message), d.dismiss()))
        page.goto(page_path.as_uri())
        page.wait_for_load_state("load")
        imgs = page.locator("img").count()
        text = page.locator(selector).first.text_content()
        return fired, imgs, text, page.evaluate("typeof window.replay")


def test_hostile_labels_in_the_replay_page_in_chromium(random_record, tmp_path):
    path = write_replay_html(_hostile(random_record), tmp_path / "game.html")
    fired, imgs, h1, replay = _dialogs_and_text(path, "h1")
    assert fired == [] and imgs == 0 and replay == "object"  # the page's script ran, no other did
    assert h1 == f"{HOSTILE[0]} vs {HOSTILE[1]}, seed {random_record['seed']}"


def test_hostile_labels_in_summary_and_html_report(tmp_path):
    out = tmp_path / "match"
    players = [PlayerSpec("random", label=lab) for lab in HOSTILE]
    play_match(*players, games=4, seed=1, out=out, runner=Runner(backend="serial"),
               settings=GameSettings(GameConfig(layout=SMALL)))
    summary = (out / "summary.md").read_text()
    assert not re.search(r"(?<!\\)[<>]", summary) and "xss:{{DATA}}\\<img src=x onerror=alert(1)\\>" in summary
    report = write_html_report(out)
    assert "<img" not in report.read_text()
    fired, imgs, h1, _ = _dialogs_and_text(report, "h1")
    assert fired == [] and imgs == 0 and h1 == f"Match: {HOSTILE[0]} vs {HOSTILE[1]}"
    for page in (out / "replays").glob("*.html"):
        fired, imgs, h1, replay = _dialogs_and_text(page, "h1")
        assert fired == [] and imgs == 0 and replay == "object" and HOSTILE[1] in h1


def test_labels_that_look_like_formulas_still_get_their_plots(tmp_path):
    """matplotlib reads ``$...$`` as mathtext and raises on a broken formula: the plots
    show such a label as text instead of losing the summary."""
    from evaluation import run_league

    labels = ("a$\\frac{1}{$", "$^$ b")
    players = [PlayerSpec("random", label=lab) for lab in labels]
    out = tmp_path / "match"
    play_match(*players, games=4, seed=1, out=out, runner=Runner(backend="serial"), settings=GameSettings(GameConfig(layout=SMALL)))
    assert (out / "winrate.png").stat().st_size > 1000 and "winrate.png" in (out / "summary.md").read_text()
    league = tmp_path / "league"
    run_league(players, games=4, seed=1, out=league, runner=Runner(backend="serial"), settings=GameSettings(GameConfig(layout=SMALL)))
    assert (league / "ratings.png").stat().st_size > 1000 and "ratings.png" in (league / "summary.md").read_text()
