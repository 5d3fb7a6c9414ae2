"""A pickled learner state (skrl's agent file) is code: unpickling it runs whatever it
holds. Saving writes its sha256 into the JSON file beside it; loading checks that digest
first, so only a file this project wrote (and nobody changed since) is unpickled unless
the user passes ``--trust``. The digest tells a foreign or altered file from ours; it is
no signature (whoever can write both files can forge it).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

TRUST_HELP = "load a pickled learner state whose digest does not match (unpickling runs code stored in the file)"


def sidecar(path: str | Path) -> Path:
    """The JSON file beside a pickle (``skrl_agent.pkl`` -> ``skrl_agent.json``)."""
    return Path(path).with_suffix(".json")


def sha256(path: str | Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def write_sidecar(path: str | Path, **fields: Any) -> None:
    """Write ``fields`` and the pickle's sha256 beside it."""
    sidecar(path).write_text(json.dumps({**fields, "sha256": sha256(path)}))


def read_sidecar(path: str | Path) -> dict[str, Any]:
    """The sidecar's fields ({} if it is missing or not a JSON object)."""
    try:
        d = json.loads(sidecar(path).read_text())
    except (OSError, ValueError, RecursionError):
        return {}
    return d if isinstance(d, dict) else {}


def check_pickle(path: str | Path, *, trust: bool = False) -> None:
    """Refuse to unpickle ``path`` unless its sha256 is the one recorded beside it
    (``trust``: load it anyway).

    Raises:
        ValueError: one line: the file is missing, or its digest is absent or differs.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: missing (no learner state to load)")
    if trust:
        return
    want = read_sidecar(path).get("sha256")
    if want != sha256(path):
        why = "no sha256 recorded" if want is None else "its sha256 differs from the one recorded"
        raise ValueError(f"{path}: loading a pickled learner state executes code stored in it, and this one was not "
                         f"written by this project ({why} in {sidecar(path).name}); pass --trust to load it anyway")
