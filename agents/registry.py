"""Make a player by name, by ``module:Class`` path, or from a player directory."""

from __future__ import annotations

import functools
import importlib
import inspect
import json
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

from agents.core import Policy

REGISTRY: dict[str, str] = {
    "random": "agents.random_agent:RandomAgent",
    "basic": "agents.basic:BasicAgent",
    "basic_pro": "agents.basic_pro:BasicAgentPro",
    "new": "agents.new_agent:NewAgent",
    "champion": "agents.champion:ChampionAgent",
}
"""Short names to ``module:Class`` paths (imported lazily)."""
CHAMPION_SWITCHES = ("book", "position", "safety", "veto", "adaptive", "rich")
"""The champion's ingredients that a constructor switch turns off (``docs/agents.md``)."""
VARIANTS: dict[str, tuple[str, dict[str, Any]]] = {
    **{f"champion-no-{k}": ("champion", {k: False}) for k in CHAMPION_SWITCHES},
    "champion-no-risk": ("champion", {"risk": 0.0}),
}
"""Named parameter sets of a registered player: ``name -> (player, params)``, e.g. the
champion with one ingredient off (its ablation), playable by name from ``pool-arena``."""
PLAYER_FILE = "player.json"
"""A player directory (e.g. a training checkpoint) holds this file:
``{"player": "module:Class", "params": {...}}``; the class is built with ``path=<the
directory>`` and those params."""


def register(name: str, target: str | Callable[..., Policy]) -> None:
    """Add a short name for a player class (a ``module:Class`` path or the class)."""
    REGISTRY[name] = target  # type: ignore[assignment]


def resolve(spec: str) -> Callable[..., Policy]:
    """The class or factory a name, variant name (:data:`VARIANTS`), ``module:Class``
    path or player directory stands for."""
    if spec in VARIANTS:
        base, params = VARIANTS[spec]
        return functools.partial(resolve(base), **params)
    target = REGISTRY.get(spec, spec)
    if isinstance(target, str) and (Path(target) / PLAYER_FILE).is_file():
        return _directory_player(Path(target))
    if callable(target):
        return target
    if ":" not in target:
        raise ValueError(f"unknown player {spec!r}: use one of {sorted(REGISTRY) + sorted(VARIANTS)} or 'module:Class'")
    module, _, attr = target.partition(":")
    try:
        obj = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as e:
        raise ValueError(f"cannot load player {spec!r}: {e}") from e
    except (Exception, SystemExit) as e:  # noqa: BLE001 - the module itself is broken (SyntaxError, raises)
        raise ValueError(f"cannot load player {spec!r}: importing {module} raised {_error_line(e)}") from e
    return obj


def _error_line(e: BaseException) -> str:
    """``Type: message at file:line`` (the innermost frame), on one line."""
    frames = traceback.extract_tb(e.__traceback__)[-1:] if e.__traceback__ else []
    where = f" at {frames[0].filename}:{frames[0].lineno}" if frames and not isinstance(e, SyntaxError) else ""
    return " ".join(f"{type(e).__name__}: {e}{where}".split())


def _directory_player(path: Path) -> Callable[..., Policy]:
    try:
        meta = json.loads((path / PLAYER_FILE).read_text())
        cls = resolve(str(meta["player"]))
        params = dict(meta.get("params") or {})
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise ValueError(f"cannot load player directory {str(path)!r}: {PLAYER_FILE}: {e}") from e
    return functools.partial(cls, path=str(path), **params)


def make(spec: str, *, rules: Any = None, **params) -> Policy:
    """``make("random")``, ``make("new", seed=1, rules="standard")``,
    ``make("my.module:MyPlayer")``, ``make("path/to/checkpoint")`` (a player directory).

    ``rules`` (a ruleset name or object, None: the player's default) is passed to
    players whose constructor takes a ``rules`` argument (or ``**kwargs``); a player
    without one is built without it and plays from its observation alone.
    """
    factory = resolve(spec)
    if rules is not None and _accepts(factory, "rules"):
        params["rules"] = rules
    policy = factory(**params)
    if not callable(getattr(policy, "act", None)):
        raise TypeError(f"player {spec!r} has no act(observation) method")
    return policy


def _accepts(factory: Callable[..., Any], name: str) -> bool:
    try:
        ps = inspect.signature(factory).parameters.values()
    except (TypeError, ValueError):
        return False
    return any(p.name == name or p.kind is p.VAR_KEYWORD for p in ps)
