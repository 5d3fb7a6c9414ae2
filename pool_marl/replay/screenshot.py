"""A PNG of a replay page, taken in headless Debian chromium (via Playwright).

    pool-arena screenshot game.html replay.png --shot 3 --at 0.5

Needs the ``playwright`` Python package (a dev dependency) and a chromium binary
(``apt-get install chromium``); Playwright's own browser download is never used.
"""

from __future__ import annotations

import shutil
from contextlib import contextmanager
from pathlib import Path

CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]


def chromium_path() -> str | None:
    """The system chromium, or None."""
    return shutil.which("chromium") or shutil.which("chromium-browser")


@contextmanager
def browser():
    """A headless chromium (Playwright ``Browser``), closed on exit."""
    from playwright.sync_api import sync_playwright

    exe = chromium_path()
    if exe is None:
        raise FileNotFoundError("no chromium on PATH (Debian: apt-get install chromium)")
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=exe, args=CHROMIUM_ARGS)
        try:
            yield b
        finally:
            b.close()


def screenshot(html: str | Path, png: str | Path, *, shot: int = 1, at: float = 0.5,
               width: int = 1480, height: int = 760) -> Path:
    """Photograph ``html`` during shot ``shot`` (1-based), ``at`` of the way through it."""
    png = Path(png)
    png.parent.mkdir(parents=True, exist_ok=True)
    with browser() as b:
        page = b.new_page(viewport={"width": width, "height": height})
        page.goto(Path(html).resolve().as_uri())
        page.wait_for_function("window.replay !== undefined")
        page.evaluate(f"window.replay.seekTime({int(shot) - 1}, {float(at)})")
        page.screenshot(path=str(png), full_page=False)
    return png
