"""The replay page in a real headless browser (Debian's chromium driven by Playwright).

Skipped when chromium or Playwright is missing locally; under CI (``CI`` set) their
absence is a failure, since ``.ci/run`` installs chromium.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from pool_marl.config import GameConfig
from pool_marl.replay import replay_data, write_replay_html
from pool_marl.replay.screenshot import browser, chromium_path

ARTIFACTS = Path(__file__).resolve().parents[2] / "test-artifacts"


def _browser_or_skip():
    """``pool_marl.replay.screenshot.browser``, or skip (fail under CI) without it."""
    missing = None
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        missing = "playwright is not installed"
    if missing is None and chromium_path() is None:
        missing = "no chromium on PATH"
    if missing:
        if os.environ.get("CI"):
            pytest.fail(f"{missing} (CI must run the browser test: see .ci/run)")
        pytest.skip(missing)
    return browser


def _close(a: dict, b: dict, tol: float = 1e-12) -> bool:
    return set(a) == set(b) and all(abs(a[k][i] - b[k][i]) <= tol for k in a for i in (0, 1))


def test_replay_page_in_headless_chromium(random_record, tmp_path):
    open_browser = _browser_or_skip()
    page_path = write_replay_html(random_record, tmp_path / "game.html")
    shots = random_record["shots"]
    problems: list[str] = []
    with open_browser() as b:
        page = b.new_page(viewport={"width": 1480, "height": 820})
        page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}")
                if m.type in ("error", "warning") else None)
        page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
        page.on("request", lambda r: problems.append(f"request: {r.url}")
                if not r.url.startswith("file://") else None)
        page.goto(page_path.as_uri())
        page.wait_for_function("window.replay !== undefined")

        assert page.locator("#shots tbody tr").count() == len(shots)
        assert page.evaluate("window.replay.nShots") == len(shots)
        assert _close(page.evaluate("window.replay.positions()"), random_record["initial"])

        # "next shot" leaves the balls where the record says each shot left them
        for k, shot in enumerate(shots, 1):
            page.click("#next")
            assert page.evaluate("window.replay.shotIndex()") == k
            assert page.get_attribute("#table", "data-shot") == str(k)
            assert _close(page.evaluate("window.replay.positions()"), shot["after"]), k
        page.click("#prev")
        assert _close(page.evaluate("window.replay.positions()"), shots[-2]["after"])

        # play shot 1: the balls move along the trajectory, then rest at its "after"
        page.evaluate("window.replay.seek(0)")
        page.select_option("#speed", "4")
        page.click("#play")
        page.wait_for_function("window.replay.animating()")
        page.wait_for_timeout(150)
        mid = page.evaluate("window.replay.positions()")
        assert not _close(mid, random_record["initial"], tol=1e-6)
        page.wait_for_function("window.replay.shotIndex() >= 1", timeout=20_000)
        page.click("#play")  # pause
        page.evaluate("window.replay.seek(1)")
        assert _close(page.evaluate("window.replay.positions()"), shots[0]["after"])

        # half-way through shot 2 the balls are on the sampled trajectory
        s2 = replay_data(random_record)["shots"][1]
        page.evaluate("window.replay.seekTime(1, 0.5)")
        f = 0.5 * s2["duration"] / s2["dt"]
        got = page.evaluate("window.replay.positions()")
        assert "cue" in got and "cue" in s2["tracks"]
        for ball, tr in s2["tracks"].items():
            if ball not in got:  # already in a pocket
                assert s2["pocketed_frame"][ball] <= f
                continue
            xy = [(tr[i] / 1e5, tr[i + 1] / 1e5) for i in range(0, len(tr), 2)]
            a, b = xy[min(int(f), len(xy) - 1)], xy[min(int(f) + 1, len(xy) - 1)]
            for d in (0, 1):  # between the two samples around t
                assert min(a[d], b[d]) - 1e-9 <= got[ball][d] <= max(a[d], b[d]) + 1e-9

        # a screenshot mid-shot, as a test artefact
        page.evaluate("window.replay.setSpeed(1); window.replay.playShot(1)")
        page.wait_for_timeout(400)
        ARTIFACTS.mkdir(exist_ok=True)
        out = ARTIFACTS / "replay.png"
        page.screenshot(path=str(out), full_page=True)
        assert out.stat().st_size > 10_000
    assert problems == []


def test_shot_list_is_whole_at_1280_px_with_long_labels(tmp_path):
    import agents
    from evaluation.game import play_game
    from evaluation.settings import GameSettings

    open_browser = _browser_or_skip()
    long = ("benchmarks/results/selfplay/gen_004_with_a_much_longer_folder_name",
            "my_research_players.module_with_a_long_name:AVeryLongPlayerClassName")
    record = play_game((agents.make("random"), agents.make("random")), 0,
                       GameSettings(GameConfig(layout={"cue": (0.5, 0.6), "1": (0.25, 1.5), "9": (0.75, 1.5), "8": (0.5, 1.75)})),
                       names=long).to_dict()
    page_path = write_replay_html(record, tmp_path / "long.html")
    with open_browser() as b:
        page = b.new_page(viewport={"width": 1280, "height": 800})
        page.goto(page_path.as_uri())
        page.wait_for_function("window.replay !== undefined")
        fit = page.evaluate("""() => {
            const log = document.getElementById("log");
            const cells = [...document.querySelectorAll("#shots th, #shots td")];
            return {page: document.documentElement.scrollWidth - window.innerWidth,
                    log: log.scrollWidth - log.clientWidth,
                    out: cells.filter((c) => c.getBoundingClientRect().right > window.innerWidth).length,
                    cells: cells.length,
                    titles: [...document.querySelectorAll("#shots td.player")].map((c) => c.title)};
        }""")
        assert fit["cells"] > 6 * len(record["shots"])
        assert fit["page"] <= 0 and fit["log"] <= 0 and fit["out"] == 0, fit
        assert {t.split(" ", 1)[1] for t in fit["titles"]} == set(long)  # the whole label on hover
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "replay-1280-long-labels.png"), full_page=True)
