"""Make a player by name or by ``module:Class`` path."""

from __future__ import annotations

import importlib
from collections.abc import Callable

from agents.core import Policy

REGISTRY: dict[str, str] = {
    "random": "agents.random_agent:RandomAgent",
    "basic": "agents.basic:BasicAgent",
    "basic_pro": "agents.basic_pro:BasicAgentPro",
    "new": "agents.new_agent:NewAgent",
}
"""Short names to ``module:Class`` paths (imported lazily)."""


def register(name: str, target: str | Callable[..., Policy]) -> None:
    """Add a short name for a player class (a ``module:Class`` path or the class)."""
    REGISTRY[name] = target  # type: ignore[assignment]


def resolve(spec: str) -> Callable[..., Policy]:
    """The class or factory a name / ``module:Class`` path stands for."""
    target = REGISTRY.get(spec, spec)
    if callable(target):
        return target
    if ":" not in target:
        raise ValueError(f"unknown player {spec!r}: use one of {sorted(REGISTRY)} or 'module:Class'")
    module, _, attr = target.partition(":")
    try:
        obj = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as e:
        raise ValueError(f"cannot load player {spec!r}: {e}") from e
    return obj


def make(spec: str, **params) -> Policy:
    """``make("random")``, ``make("new", seed=1)``, ``make("my.module:MyPlayer")``."""
    policy = resolve(spec)(**params)
    if not callable(getattr(policy, "act", None)):
        raise TypeError(f"player {spec!r} has no act(observation) method")
    return policy
