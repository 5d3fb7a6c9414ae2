"""Untrusted text (player labels, specs, error messages) placed in Markdown summaries.

A label is whatever a user or a plug-in player called itself; in ``summary.md`` it must
stay text in any renderer: no raw HTML, no link, no broken table.
"""

from __future__ import annotations

import re
from typing import Any

_SPECIAL = re.compile(r"([\\`<>&\[\]|])")


def md_text(x: Any) -> str:
    """``x`` as inline Markdown text: one line, with the characters that could start
    HTML, an entity, a link, a code span or a table cell backslash-escaped."""
    return _SPECIAL.sub(r"\\\1", " ".join(str(x).split()))


def md_code(x: Any) -> str:
    """``x`` as an inline code span (HTML is never interpreted in one), its fence longer
    than any run of backticks inside."""
    s = " ".join(str(x).split())
    fence = "`" * (1 + max((len(r) for r in re.findall(r"`+", s)), default=0))
    pad = " " if s.startswith("`") or s.endswith("`") else ""
    return f"{fence}{pad}{s}{pad}{fence}"
