"""Make a player by name, by ``module:Class`` path, or from a player directory.

A name or ``module:Class`` path comes from the person running the command; a player
directory is data (a checkpoint someone sent), so its ``player.json`` may only name a
checkpoint kind (:func:`checkpoint_kinds`): reading a folder never imports a module the
folder chose.
"""

from __future__ import annotations

import functools
import importlib
import inspect
import json
import traceback
from collections.abc import Callable
from importlib import metadata
from pathlib import Path
from typing import Any

from agents.core import Policy
from pool_marl.records import check_schema_version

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
``{"schema_version": 1, "player": "<checkpoint kind>", "params": {...}}`` (no version:
version 1); the kind's class is built with ``path=<the directory>`` and those params."""
CHECKPOINT_GROUP = "pool_marl.checkpoints"
"""The entry-point group of checkpoint kinds: ``name = "module:Class"`` (this project
declares ``learned`` in ``pyproject.toml``)."""
CHECKPOINTS: dict[str, str | Callable[..., Policy]] = {}
"""Checkpoint kinds registered at run time (:func:`register_checkpoint`), beside the
entry points."""


def register(name: str, target: str | Callable[..., Policy]) -> None:
    """Add a short name for a player class (a ``module:Class`` path or the class)."""
    REGISTRY[name] = target  # type: ignore[assignment]


def register_checkpoint(name: str, target: str | Callable[..., Policy]) -> None:
    """Allow ``{"player": name}`` in a ``player.json`` (this process only; other
    processes see the entry points of :data:`CHECKPOINT_GROUP`)."""
    CHECKPOINTS[name] = target


def checkpoint_kinds() -> dict[str, str | Callable[..., Policy]]:
    """The player classes a ``player.json`` may name: kind -> ``module:Class`` or class."""
    kinds: dict[str, str | Callable[..., Policy]] = {
        ep.name: ep.value for ep in metadata.entry_points(group=CHECKPOINT_GROUP)}
    kinds.update(CHECKPOINTS)
    return kinds


def _checkpoint_class(kind: Any) -> Callable[..., Policy]:
    """The class of a checkpoint kind, or of the ``module:Class`` path a kind stands
    for (the form ``player.json`` files were written in before kinds had names)."""
    kinds = checkpoint_kinds()
    if isinstance(kind, str):
        target = kinds.get(kind)
        if target is None:
            target = next((t for t in kinds.values() if t == kind), None)
        if target is not None:
            return target if callable(target) else _import(target, kind)
    known = f"one of {sorted(kinds)}" if kinds else "none is installed: reinstall the project, e.g. `uv sync`"
    raise ValueError(f"'player' is {kind!r}, not a checkpoint kind ({known}); "
                     "a player directory cannot name other code")


def _import(target: str, spec: str) -> Callable[..., Policy]:
    module, _, attr = target.partition(":")
    try:
        return getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as e:
        raise ValueError(f"cannot load player {spec!r}: {e}") from e
    except (Exception, SystemExit) as e:  # noqa: BLE001 - the module itself is broken (SyntaxError, raises)
        raise ValueError(f"cannot load player {spec!r}: importing {module} raised {_error_line(e)}") from e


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
    return _import(target, spec)


def _error_line(e: BaseException) -> str:
    """``Type: message at file:line`` (the innermost frame), on one line."""
    frames = traceback.extract_tb(e.__traceback__)[-1:] if e.__traceback__ else []
    where = f" at {frames[0].filename}:{frames[0].lineno}" if frames and not isinstance(e, SyntaxError) else ""
    return " ".join(f"{type(e).__name__}: {e}{where}".split())


def _directory_player(path: Path) -> Callable[..., Policy]:
    """The checkpoint kind's class with the directory bound; the kind's
    ``check_checkpoint(path)`` (if it has one) refuses broken files here, before a game."""
    where = f"player directory {str(path)!r}: {PLAYER_FILE}"
    try:
        meta = json.loads((path / PLAYER_FILE).read_text())
        if not isinstance(meta, dict) or "player" not in meta:
            raise ValueError('expected {"player": "<checkpoint kind>", "params": {...}}')
        check_schema_version(meta, "player.json")
        params = meta.get("params") or {}
        if not isinstance(params, dict) or "path" in params:
            raise ValueError("'params' must be an object of constructor arguments other than 'path'")
        cls = _checkpoint_class(meta["player"])
    except (OSError, ValueError, RecursionError) as e:
        raise ValueError(f"cannot load {where}: {e}") from None
    check = getattr(cls, "check_checkpoint", None)
    if check is not None:
        try:
            check(path)
        except (OSError, ValueError) as e:
            raise ValueError(f"broken checkpoint {str(path)!r}: {e}") from None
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
