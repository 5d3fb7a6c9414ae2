"""A browser replay of a recorded game: one self-contained HTML file.

>>> from pool_marl.replay import write_replay_html
>>> write_replay_html(record, "game.html")  # doctest: +SKIP

The page (inline CSS, JS and data; it needs no network) animates every shot from its
real trajectory: each shot is re-simulated from the recorded table before it with the
recorded played action and no noise, and sampled at fixed time steps
(:mod:`pool_marl.replay.data`). Controls: play / pause, previous / next shot, speed;
beside the table, the shot list. ``window.replay`` exposes the page's state
(``positions()``, ``shotIndex()``, ``next()`` ...) for tests and scripts.
"""

from __future__ import annotations

import html
import json
from importlib import resources
from pathlib import Path
from typing import Any

from pool_marl.render import DT
from pool_marl.replay.data import REST_TOLERANCE, replay_data, rest_error

__all__ = ["REST_TOLERANCE", "replay_data", "replay_html", "rest_error", "write_replay_html"]


def _asset(name: str) -> str:
    return resources.files(__package__).joinpath(name).read_text(encoding="utf-8")


def replay_html(record: Any, *, dt: float = DT, title: str | None = None) -> str:
    """The replay page of ``record`` (a GameRecord or its dict) as an HTML string."""
    data = replay_data(record, dt=dt)
    if title is None:
        g = data["game"]
        pl = g["players"]
        title = f"{pl.get('player_0', 'player_0')} vs {pl.get('player_1', 'player_1')}, seed {g['seed']}"
    blob = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    page = _asset("page.html")
    for key, value in (("{{CSS}}", _asset("replay.css")), ("{{JS}}", _asset("replay.js")),
                       ("{{TITLE}}", html.escape(title)), ("{{DATA}}", blob)):
        page = page.replace(key, value)
    return page


def write_replay_html(record: Any, out_path: str | Path, *, dt: float = DT,
                      title: str | None = None) -> Path:
    """Write the replay page of ``record`` to ``out_path`` (folders made as needed).

    Args:
        record: a GameRecord, or its dict (one line of a match's records).
        out_path: the HTML file to write.
        dt: trajectory sampling step (s).
        title: the page title (default: the players and the seed).

    Returns:
        The path written.
    """
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(replay_html(record, dt=dt, title=title), encoding="utf-8")
    return out
