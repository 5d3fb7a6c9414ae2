"""Ball-cushion resolutions to check the compiled resolver (``pool_marl.engine.cushion``)
against stock pooltool's: the inputs of every cushion event of stock simulations of the
shot sets (captured by wrapping the resolvers), and adversarial ones (grazing angles,
heavy spin, airborne and nearly still balls, balls leaving the cushion).

A case holds the ball and the cushion before resolution; :func:`stock` and
:func:`compiled` resolve it, each returning ``(rvw, s)`` or ``("raised", error type)``
(the compiled resolver: ``FALLBACK``, where the loop hands the event to stock)."""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

import pooltool as pt
from pooltool.objects.ball.datatypes import BallParams, BallState
from pooltool.objects.table.components import CircularCushionSegment, LinearCushionSegment
from pooltool.physics.resolve.ball_cushion.stronge_compliant.model import (
    StrongeCompliantCircular,
    StrongeCompliantLinear,
)
from pooltool.physics.resolve.stronge_compliant import resolve_collinear_compliant_frictional_inelastic_collision
from pool_marl.engine import cushion as compiled_cushion
from pool_marl.engine.jit import kernel
from pool_marl.table_state import BALL_PARAMS, TABLE

from benchmarks.shot_sets import breaks, clusters, game_tables, jaws, layouts

OMEGA_RATIO = 1.8  # pooltool's default resolver


@dataclass(frozen=True)
class Case:
    rvw: np.ndarray
    s: int
    params: BallParams
    cushion: LinearCushionSegment | CircularCushionSegment
    omega_ratio: float = OMEGA_RATIO

    @property
    def linear(self) -> bool:
        return isinstance(self.cushion, LinearCushionSegment)


def stock(case: Case):
    """Stock pooltool's resolution of ``case`` (a fresh ball, the resolver's own copy)."""
    model = (StrongeCompliantLinear if case.linear else StrongeCompliantCircular)(omega_ratio=case.omega_ratio)
    ball = pt.Ball(id="cue", state=BallState(case.rvw.copy(), case.s, 0.0), params=case.params)
    try:
        out, _ = model.resolve(ball, case.cushion, inplace=False)
    except Exception as e:  # noqa: BLE001 - pooltool's assertions and scipy's errors
        return ("raised", type(e).__name__)
    return out.state.rvw, out.state.s


def compiled_args(case: Case) -> tuple:
    p, c = case.params, case.cushion
    geometry = (c.p1, c.p2) if case.linear else (c.center, float(c.radius))
    return (case.rvw, case.s, p.R, p.m, p.f_c, p.e_c, *geometry, case.omega_ratio)


def compiled(case: Case):
    f = compiled_cushion.resolve_linear if case.linear else compiled_cushion.resolve_circular
    rvw, s, code = f(*compiled_args(case))
    if code == compiled_cushion.FALLBACK:
        return ("raised", "FALLBACK")
    return rvw, s


def raised(result) -> bool:
    return isinstance(result[0], str)


def same(a, b) -> bool:
    """Both raised (stock) / fell back (compiled), or equal results bit for bit (two
    states, or two (v_t_f, v_n_f) pairs)."""
    if raised(a) or raised(b):
        return raised(a) and raised(b)
    return np.asarray(a[0]).tobytes() == np.asarray(b[0]).tobytes() and np.asarray(a[1]).tobytes() == np.asarray(b[1]).tobytes()


@contextmanager
def capturing(cases: list[Case]):
    """Record the input of every Stronge cushion resolution run inside."""
    originals = {cls: cls.resolve for cls in (StrongeCompliantLinear, StrongeCompliantCircular)}

    def wrap(cls):
        def resolve(self, ball, cushion, inplace=False):
            cases.append(Case(ball.state.rvw.copy(), int(ball.state.s), ball.params, cushion, self.omega_ratio))
            return originals[cls](self, ball, cushion, inplace)
        return resolve

    for cls in originals:
        cls.resolve = wrap(cls)
    try:
        yield cases
    finally:
        for cls, f in originals.items():
            cls.resolve = f


def from_shots(shots) -> list[Case]:
    """The cushion resolutions of stock simulations of ``shots`` ((state, action,
    max_events) as in ``shot_sets``)."""
    from pool_marl.physics import build_system

    cases: list[Case] = []
    with capturing(cases):
        for state, action, max_events in shots:
            try:
                pt.simulate(build_system(state, action), inplace=True, max_events=max_events)
            except Exception:  # noqa: BLE001, S112 - a shot pooltool fails still yields its cases
                continue
    return cases


def real(n_breaks: int, n_layouts: int, n_clusters: int, n_jaws: int, n_games: int, seed: int) -> list[Case]:
    shots = (breaks(n_breaks, seed) + breaks(n_breaks, seed + 1, noise=True) + layouts(n_layouts, seed)
             + layouts(n_layouts, seed + 1, noise=True, n_balls=3) + clusters(n_clusters, seed)
             + jaws(n_jaws, seed) + jaws(n_jaws, seed + 1, noise=True))
    if n_games:
        shots += game_tables(n_games, seed)
    return from_shots(shots)


def adversarial(n: int, seed: int) -> list[Case]:
    """Balls touching (or a hair off) a cushion of the default table in every way:
    grazing and head-on, slow and fast, heavy side/top/back spin, lifted or airborne
    (z above R, vertical speed), at rest or spinning in place, leaving the cushion,
    other ball parameters and omega ratios."""
    rng = np.random.default_rng(seed)
    linear = list(TABLE.cushion_segments.linear.values())
    circular = list(TABLE.cushion_segments.circular.values())
    cases = []
    for k in range(n):
        params = BALL_PARAMS
        if rng.random() < 0.15:
            params = BallParams(m=float(rng.uniform(0.1, 0.3)), R=float(rng.uniform(0.02, 0.04)),
                                f_c=float(rng.choice([1e-9, 1e-3, rng.uniform(0.01, 0.8)])),
                                e_c=float(rng.uniform(0.3, 1.0)))
        R = params.R
        use_linear = rng.random() < 0.6
        if use_linear:
            c = linear[int(rng.integers(len(linear)))]
            along = c.p1 + rng.uniform(-0.1, 1.1) * (c.p2 - c.p1)
            n = c.normal * (1 if rng.random() < 0.5 else -1)
        else:
            c = circular[int(rng.integers(len(circular)))]
            ang = rng.uniform(0, 2 * np.pi)
            n = np.array([np.cos(ang), np.sin(ang), 0.0])
            along = c.center + c.radius * n
        gap = float(rng.choice([0.0, 1e-9, -1e-9, 1e-7, 5e-7, -5e-7, 3e-6, -3e-6, 1e-3]))
        pos = np.array([along[0], along[1], R]) + (R + gap) * np.array([n[0], n[1], 0.0])
        if rng.random() < 0.15:
            pos[2] = R + float(rng.uniform(0, 0.05))  # airborne (jump shots)
        # velocity: mostly into the cushion, at any angle down to grazing
        speed = float(rng.choice([rng.uniform(0, 1e-6), rng.uniform(1e-4, 0.05), rng.uniform(0.05, 3),
                                  rng.uniform(3, 12)]))
        graze = float(rng.choice([rng.uniform(0, np.pi / 2), np.pi / 2 - 10 ** rng.uniform(-12, -2),
                                  np.pi / 2, 0.0]))
        t_dir = np.array([-n[1], n[0], 0.0]) * (1 if rng.random() < 0.5 else -1)
        into = -n if rng.random() < 0.9 else n  # a tenth leave the cushion
        v = speed * (np.cos(graze) * into + np.sin(graze) * t_dir)
        if rng.random() < 0.15:
            v[2] = float(rng.uniform(-2, 2))
        w_scale = float(rng.choice([0.0, rng.uniform(0, 30), rng.uniform(0, 30), rng.uniform(30, 300)]))
        w = rng.normal(0, 1, 3) * w_scale
        if rng.random() < 0.2:  # rolling: w = z x v / R
            w = np.array([-v[1], v[0], 0.0]) / R
        s = int(rng.choice([pt.constants.sliding] * 5 + [pt.constants.rolling] * 3
                           + [pt.constants.spinning, pt.constants.stationary]))
        if s == pt.constants.stationary:
            v, w = np.zeros(3), np.zeros(3)
        elif s == pt.constants.spinning:
            v, w = np.zeros(3), np.array([0.0, 0.0, float(rng.normal(0, 50))])
        omega_ratio = OMEGA_RATIO if rng.random() < 0.8 else float(rng.uniform(1.05, 1.95))
        cases.append(Case(np.array([pos, v, w], dtype=np.float64), s, params, c, omega_ratio))
    return cases


def collisions_1d(n: int, seed: int) -> list[tuple]:
    """Arguments of the 1-D Stronge solve (``v_t_0, v_n_0, m, beta_t, beta_n, mu, e_n,
    k_n, eta_squared``) over wide ranges, their tangential/normal ratio drawn in each of
    its three regimes (gross slip, stick then slip, slip-stick-slip) and on and near
    the regimes' borders, where the solve takes its shortcuts."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        mu = float(rng.choice([rng.uniform(1e-3, 1), 0.2, 10 ** rng.uniform(-9, 0)]))
        e = float(rng.choice([0.85, rng.uniform(0.05, 1.0), 1.0]))
        omega_ratio = float(rng.choice([OMEGA_RATIO, rng.uniform(1.01, 1.99)]))
        eta = 3.5 / omega_ratio**2
        v_n = -float(10 ** rng.uniform(-8, 1.3))
        stick, slip = mu * eta, mu * ((1 + e) * 3.5 - eta / e)
        ratio = float(rng.choice([
            stick * rng.random(), stick + (slip - stick) * rng.random(), 1.3 * slip * rng.random(),
            stick, slip, stick * (1 + rng.normal(0, 1e-5)), slip * (1 + rng.normal(0, 1e-5)),
            0.0, rng.uniform(0, 1e-7), mu * 3.5, mu * 3.5 * (1 + rng.normal(0, 1e-12)),
        ]))
        v_t = min(ratio * v_n, 0.0)
        out.append((v_t, v_n, float(rng.uniform(0.1, 0.3)), 3.5, 1.0, mu, e, 1e3, eta))
    return out


def stock_1d(args: tuple):
    try:
        return resolve_collinear_compliant_frictional_inelastic_collision(*args)
    except Exception as e:  # noqa: BLE001
        return ("raised", type(e).__name__)


def compiled_1d(args: tuple):
    v_t_f, v_n_f, code = compiled_cushion.stronge_1d(*args)
    return ("raised", "FALLBACK") if code == compiled_cushion.FALLBACK else (v_t_f, v_n_f)


def as_arrays(cases: list[Case]) -> tuple[np.ndarray, ...]:
    """The cases as the arrays :func:`resolve_arrays` takes: linear (bool), rvw, s,
    P (R, m, f_c, e_c), G (p1, p2 of a linear cushion; centre, radius of a circular
    one), omega_ratio."""
    G = np.zeros((len(cases), 6))
    for k, c in enumerate(cases):
        G[k] = [*c.cushion.p1, *c.cushion.p2] if c.linear else [*c.cushion.center, c.cushion.radius, 0.0, 0.0]
    return (np.array([c.linear for c in cases]), np.array([c.rvw for c in cases]),
            np.array([c.s for c in cases]),
            np.array([[c.params.R, c.params.m, c.params.f_c, c.params.e_c] for c in cases]), G,
            np.array([c.omega_ratio for c in cases]))


@kernel
def resolve_arrays(linear, rvw, s, P, G, omega_ratio):
    """Every case resolved inside one compiled loop, as the compiled event loop calls
    the resolvers (the engine's decorator: the resolvers are compiled into their caller,
    so they get its float error model, numpy's): the new states and the codes."""
    out = np.empty_like(rvw)
    codes = np.empty(rvw.shape[0], dtype=np.int64)
    for k in range(rvw.shape[0]):
        if linear[k]:
            res, _, code = compiled_cushion.resolve_linear(rvw[k], s[k], P[k, 0], P[k, 1], P[k, 2], P[k, 3],
                                                           G[k, 0:3], G[k, 3:6], omega_ratio[k])
        else:
            res, _, code = compiled_cushion.resolve_circular(rvw[k], s[k], P[k, 0], P[k, 1], P[k, 2], P[k, 3],
                                                             G[k, 0:3], G[k, 3], omega_ratio[k])
        out[k] = res
        codes[k] = code
    return out, codes


def edge_cases() -> list[Case]:
    """Hand-made corner cases on one linear and one circular cushion of the default
    table: NaN and infinite states, a ball at rest in sliding state, moving exactly
    along the cushion, exactly head-on without spin (no tangential slip: the solve's
    shortcut), tiny (subnormal) and huge speeds, pure spin."""
    lin = next(iter(TABLE.cushion_segments.linear.values()))
    circ = next(iter(TABLE.cushion_segments.circular.values()))
    R = BALL_PARAMS.R
    sliding = pt.constants.sliding
    cases = []
    for c in (lin, circ):
        if isinstance(c, LinearCushionSegment):
            n, foot = c.normal, (c.p1 + c.p2) / 2
        else:
            n, foot = np.array([1.0, 0.0, 0.0]), c.center + c.radius * np.array([1.0, 0.0, 0.0])
        pos = np.array([foot[0], foot[1], R]) + R * np.array([n[0], n[1], 0.0])
        t = np.array([-n[1], n[0], 0.0])
        for v, w in [
            (-n, np.zeros(3)), (-n * 1e-300, np.zeros(3)), (-n * 5e-324, np.zeros(3)), (-n * 1e3, np.zeros(3)),
            (t * 2.0, np.zeros(3)), (np.zeros(3), np.zeros(3)), (np.zeros(3), np.array([0.0, 0.0, 30.0])),
            (-n, np.array([np.nan, 0.0, 0.0])), (np.array([np.nan, 0.0, 0.0]), np.zeros(3)),
            (-n * np.inf, np.zeros(3)), (-n + 1e-12 * t, np.zeros(3)), (-n, t * 1e3),
        ]:
            cases.append(Case(np.array([pos, v, w]), sliding, BALL_PARAMS, c))
    return cases


def brackets(n: int, seed: int) -> list[tuple]:
    """Root-finding problems for ``toms748`` on the two slip-time functions with
    arbitrary parameters: ``(kind, p, a, b)``, ``[a, b]`` a sign change of the function
    or, more often, one end within a hair (an ulp to a millionth) of a root, where
    toms748 takes its rarer steps (the far end's value 2**50 times the near one's)."""
    import scipy.optimize

    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        kind = int(rng.integers(2))
        p = tuple(float(x) for x in rng.uniform(-3, 3, 9) * 10 ** rng.uniform(-3, 3, 9))
        ts = np.sort(rng.uniform(0, 5, 40))
        fs = [compiled_cushion._slip_f(kind, p, float(t)) for t in ts]
        change = [i for i in range(39) if fs[i] * fs[i + 1] < 0]
        if not change:
            continue
        a, b = float(ts[change[0]]), float(ts[change[0] + 1])
        if rng.random() < 0.7:
            try:
                r = scipy.optimize.toms748(lambda t: compiled_cushion._slip_f(kind, p, t), a, b)
            except (ValueError, RuntimeError):
                continue
            d = float(rng.choice([5e-324, 1e-300, 1e-20, 1e-16 * max(abs(r), 1e-300), 1e-12, 1e-9, 1e-6]))
            near = float(np.nextafter(r, -np.inf if rng.random() < 0.5 else np.inf))
            if rng.random() < 0.5:
                a = near - d if near < r else r - d * int(rng.integers(1, 5)) * (1 + abs(r))
            else:
                b = near + d if near > r else r + d * int(rng.integers(1, 5)) * (1 + abs(r))
            if not a < b:
                continue
        out.append((kind, p, a, b))
    return out


def stock_root(problem: tuple):
    import scipy.optimize

    kind, p, a, b = problem
    try:
        return (scipy.optimize.toms748(lambda t: compiled_cushion._slip_f(kind, p, t), a, b),)
    except (ValueError, RuntimeError) as e:
        return ("raised", type(e).__name__)


def compiled_root(problem: tuple):
    root, ok = compiled_cushion._toms748(*problem)
    return (root,) if ok else ("raised", "FALLBACK")
