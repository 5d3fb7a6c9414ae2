"""Seeded sets of shots that exercise the event loop: full-rack breaks (some capped),
random layouts, clusters of touching balls, balls at pocket jaws, and every table of
random games, masse and jump strikes. Each shot is ``(state, action, max_events)``. The engine's bit-identity
test (tests/pool_marl/test_engine.py) and its speed benchmark
(benchmarks/pooltool_speedup.py) run the same sets."""

from __future__ import annotations

import numpy as np

from pool_marl import Action, NoiseModel, TableState, eight_ball_v0, rack
from pool_marl.action import HIGH, LOW, clip
from pool_marl.table_state import BALL_IDS, POCKETS, R, TABLE

NOISE = NoiseModel()


def _noisy(action: Action, rng, noise: bool) -> Action:
    return Action.from_array(NOISE.apply(action.to_array(), rng)) if noise else action


def _table(xy: dict[str, tuple[float, float]]) -> TableState:
    arr, pk = np.zeros((16, 2)), np.ones(16, dtype=bool)
    for bid, p in xy.items():
        i = BALL_IDS.index(bid)
        arr[i], pk[i] = p, False
    return TableState(arr, pk, 0, (None, None), 1)


def _random_action(rng) -> Action:
    arr = rng.uniform(LOW, HIGH)
    if rng.random() < 0.6:
        arr[2] = rng.uniform(0, 12)  # mostly level cues, some elevated (masse) ones
    return Action.from_array(clip(arr))


def breaks(n: int, seed: int, noise: bool = False, max_events: int = 5000):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        a = Action(float(rng.uniform(3, 8)), float(90 + rng.uniform(-6, 6)), float(rng.uniform(0, 6)),
                   float(rng.uniform(-0.3, 0.3)), float(rng.uniform(-0.3, 0.3)))
        out.append((rack(rng), _noisy(a, rng, noise), max_events))
    return out


def capped(n: int, seed: int):
    rng = np.random.default_rng(seed)
    return [(s, a, int(rng.choice([1, 2, 3, 7, 20, 60, 150]))) for s, a, _ in breaks(n, seed)]


def layouts(n: int, seed: int, noise: bool = False, n_balls: int | None = None):
    """Random tables of ``n_balls`` (default: 2 to 16) balls, no overlaps, random strikes."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        k = int(rng.integers(1, 16)) if n_balls is None else n_balls - 1
        pts: list[np.ndarray] = []
        while len(pts) < k + 1:
            p = rng.uniform((R, R), (TABLE.w - R, TABLE.l - R))
            if all(np.hypot(*(p - q)) > 2 * R for q in pts):
                pts.append(p)
        ids = ("cue",) + tuple(str(b) for b in rng.permutation(np.arange(1, 16))[:k])
        out.append((_table(dict(zip(ids, map(tuple, pts)))), _noisy(_random_action(rng), rng, noise), 5000))
    return out


def clusters(n: int, seed: int, noise: bool = False):
    """Touching balls: frozen rows and tight triangles (centres exactly 2R apart, or a
    hair more or less), the cue aimed at them from a distance."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        c = rng.uniform((0.35, 0.5), (TABLE.w - 0.35, TABLE.l - 0.5))
        gap = 2 * R + float(rng.choice([0.0, 0.0, 1e-9, -1e-9, 1e-6, 1e-4]))
        ang = rng.uniform(0, 2 * np.pi)
        u, v = np.array([np.cos(ang), np.sin(ang)]), np.array([-np.sin(ang), np.cos(ang)])
        if rng.random() < 0.5:
            pts = [c + i * gap * u for i in range(int(rng.integers(2, 6)))]
        else:
            pts = [c + i * gap * u + (j - i / 2) * gap * v for i in range(3) for j in range(i + 1)]
        ids = [str(b) for b in rng.permutation(np.arange(1, 16))[:len(pts)]]
        d = rng.uniform(0.2, 0.5)
        back = rng.uniform(-0.4, 0.4)
        cue = c - d * (np.cos(back) * u + np.sin(back) * v)
        cue = np.clip(cue, R, (TABLE.w - R, TABLE.l - R))
        xy = dict(zip(ids, map(tuple, pts)))
        xy["cue"] = tuple(cue)
        aim = np.degrees(np.arctan2(*(c - cue)[::-1])) + rng.normal(0, 3)
        a = Action(float(rng.uniform(0.5, 8)), float(aim % 360), float(rng.uniform(0, 10)),
                   float(rng.uniform(-0.4, 0.4)), float(rng.uniform(-0.4, 0.4)))
        out.append((_table(xy), _noisy(a, rng, noise), 5000))
    return out


def jaws(n: int, seed: int, noise: bool = False):
    """A ball rolled at a pocket's mouth, aimed at or beside its centre, past the jaws
    (circular cushions) or into them; sometimes an object ball sits in the mouth."""
    rng = np.random.default_rng(seed)
    out = []
    centre = np.array([TABLE.w / 2, TABLE.l / 2])
    for _ in range(n):
        pid = list(POCKETS)[int(rng.integers(6))]
        p = np.array(POCKETS[pid])
        inward = (centre - p) / np.hypot(*(centre - p))
        start = p + inward * rng.uniform(0.15, 0.6) + rng.normal(0, 0.05, 2)
        start = np.clip(start, 2 * R, (TABLE.w - 2 * R, TABLE.l - 2 * R))
        xy = {"cue": tuple(start)}
        if rng.random() < 0.5:
            xy["8"] = tuple(np.clip(p + inward * rng.uniform(0.06, 0.12), R, (TABLE.w - R, TABLE.l - R)))
        aim = np.degrees(np.arctan2(*(p - start)[::-1])) + rng.normal(0, 4)
        a = Action(float(rng.uniform(0.5, 5)), float(aim % 360), float(rng.uniform(0, 8)),
                   float(rng.uniform(-0.4, 0.4)), float(rng.uniform(-0.4, 0.4)))
        out.append((_table(xy), _noisy(a, rng, noise), 5000))
    return out


def game_tables(n_games: int, seed: int):
    """Every shot of random games of the environment (its noise on): real tables."""
    env = eight_ball_v0.env()
    out = []
    for g in range(n_games):
        env.reset(seed=seed + g)
        rng = np.random.default_rng(seed + g)
        space = env.action_space("player_0")
        for _agent in env.agent_iter():
            _, _, term, trunc, _ = env.last()
            if term or trunc:
                env.step(None)
                continue
            before = env.unwrapped.table_state
            env.step(rng.uniform(space.low, space.high))
            out.append((before, env.unwrapped.last_outcome.shot.action, 5000))
    return out


def elevated(n: int, seed: int, noise: bool = False):
    """Masse and jump strikes: the cue raised 30 to 90 degrees, far off centre, at balls
    of random tables."""
    rng = np.random.default_rng(seed)
    out = []
    for state, action, max_events in layouts(n, seed):
        a = Action(float(rng.uniform(0.5, 8)), action.phi, float(rng.uniform(30, 90)),
                   float(rng.uniform(-0.5, 0.5)), float(rng.uniform(-0.5, 0.5)))
        out.append((state, _noisy(a, rng, noise), max_events))
    return out


def sampled_games(rules: str, n_games: int, seed: int, per_game: int | None = None):
    """``(state, action)`` of the shots of random games under ``rules``, each action
    sampled from the ruleset's action space (under the standard rules: placements and
    calls too); at most ``per_game`` a game."""
    env = eight_ball_v0.env(rules=rules)
    out = []
    for g in range(n_games):
        env.reset(seed=seed + g)
        space = env.action_space("player_0")
        space.seed(seed + g)
        shots = 0
        for _agent in env.agent_iter():
            _, _, term, trunc, _ = env.last()
            if term or trunc or (per_game is not None and shots >= per_game):
                if not (term or trunc):
                    break
                env.step(None)
                continue
            action = space.sample()
            out.append((env.unwrapped.table_state, action))
            env.step(action)
            shots += 1
    return out
