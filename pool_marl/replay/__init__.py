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
import re
from importlib import resources
from pathlib import Path
from typing import Any

from pool_marl.render import DT
from pool_marl.replay.data import REST_TOLERANCE, replay_data, rest_error
from pool_marl.table_state import SEATS

__all__ = ["REST_TOLERANCE", "replay_data", "replay_html", "rest_error", "write_replay_html"]


def _asset(name: str) -> str:
    return resources.files(__package__).joinpath(name).read_text(encoding="utf-8")


_SLOT = re.compile(r"\{\{(CSS|JS|TITLE|DATA)\}\}")
_JSON_IN_SCRIPT = str.maketrans({"<": "\\u003c", ">": "\\u003e", "&": "\\u0026",
                                 "\u2028": "\\u2028", "\u2029": "\\u2029"})


def script_json(data: Any) -> str:
    """``data`` as JSON safe inside a ``<script>`` element: ``<``, ``>``, ``&`` and the
    line separators U+2028/2029 as ``\\u`` escapes, so no text can close the element or
    open a comment (the parsed value is unchanged)."""
    return json.dumps(data, separators=(",", ":"), allow_nan=False).translate(_JSON_IN_SCRIPT)


def fill_template(template: str, values: dict[str, str]) -> str:
    """Fill every ``{{KEY}}`` slot of ``template`` in one pass: text inside a value is
    never read as a slot. ``values`` are already escaped for where their slot is."""
    return _SLOT.sub(lambda m: values[m.group(1)], template)


def replay_html(record: Any, *, dt: float = DT, title: str | None = None) -> str:
    """The replay page of ``record`` (a GameRecord or its dict) as an HTML string.

    Player labels and the title are data: the title is HTML-escaped, the data JSON is
    escaped for a ``<script>`` element, and the page script shows labels as text."""
    data = replay_data(record, dt=dt)
    if title is None:
        g = data["game"]
        p0, p1 = (g["players"].get(seat, seat) for seat in SEATS)
        title = f"{p0} vs {p1}, seed {g['seed']}"
    return fill_template(_asset("page.html"), {
        "CSS": _asset("replay.css"), "JS": _asset("replay.js"),
        "TITLE": html.escape(title, quote=True), "DATA": script_json(data),
    })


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
