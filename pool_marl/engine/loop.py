"""The event loop of one shot, compiled: pooltool 0.6.0's ``simulate`` on arrays, from
the first search to the last event, with every default resolver compiled, writing the
event log (:mod:`pool_marl.engine.log`) as it goes.

:func:`run` takes plain arrays only and holds no Python object, so it runs without the
GIL. It returns when the shot is done, when the log is full (the caller grows it and
calls again: the loop state lives in ``LS`` and ``LT``), or when the shot leaves what
it reproduces bit for bit (the caller then hands the shot to stock pooltool)."""

from __future__ import annotations

import numpy as np

from pool_marl.engine import cushion
from pool_marl.engine.ball_ball import resolve_ball_ball
from pool_marl.engine.jit import POCKETED, SLIDING, STATIONARY, has_energy, kernel, unowned
from pool_marl.engine.pocket import resolve_pocket
from pool_marl.engine.search import (
    BALL_BALL, CIRCULAR, DONE, EB_, EC_, FC_, LINEAR, M_, OK, POCKET, R_, STICK, TIE, TRANSITION,
    next_event, refresh,
)
from pool_marl.engine.strike import strike
from pool_marl.engine.transition import resolve_transition

# What run returns.
FINISHED, CAPPED, LOG_FULL, TIED, ANOMALOUS, REFUSED = range(6)
"""The shot ended by itself; it reached ``max_events`` (every ball stopped); the log
or history is full; two kinds of event tie (pooltool then ranks them by energy); a NaN
or time running backwards; a resolver met one of pooltool's failing assertions."""

# The loop state: LS (int64) and LT (float64) columns.
LAST_A, LAST_B, NUM_EVENTS, N_LOGGED, SEQ, STICK_KNOWN, N_ROWS, CALLS = range(8)
N_LS = CALLS + 4
"""``LS[CALLS:CALLS + 4]`` counts the collision-time kernels solved: ball-ball, linear
cushion, circular cushion, pocket (what the shot's floor is made of)."""
SHOT_T, STICK_T = range(2)
N_LT = 2

# Event log columns: LI (int64) and LF (float64).
KIND, BALL_A, OTHER, S_A0, S_A1, S_B0, S_B1 = range(7)
N_LI = 7
TIME, T_A0, T_A1, T_B0, T_B1 = range(5)
RVW_A0, RVW_A1, RVW_B0, RVW_B1 = 5, 14, 23, 32
N_LF = 41

# Cue and model parameters (C and MP).
V0, PHI, THETA, A_, B_, CUE_M, END_MASS = range(7)
N_C = 7
FRIC_A, FRIC_B, FRIC_C, ENGLISH, SQUIRT, OMEGA_LINEAR, OMEGA_CIRCULAR = range(7)
N_MP = 7


@kernel(inline=True)
def any_energy(rvw, P):
    """Whether a ball has energy (pooltool's ``_system_has_energy``)."""
    for i in range(rvw.shape[0]):
        if has_energy(rvw[i], P[i, R_], P[i, M_]):
            return True
    return False


@kernel(inline=True)
def _put(LI, LF, k, i, s_col, t_col, rvw_col, rvw, s, bt):
    LI[k, s_col] = s[i]
    LF[k, t_col] = bt[i]
    for r in range(3):  # number by number: numba copies into a slice through its general broadcasting code
        for c in range(3):
            LF[k, rvw_col + 3 * r + c] = rvw[i, r, c]


@kernel
def _copy_state(rvw, i, new):
    """``rvw[i] = new``, number by number (numba's slice assignment checks shapes)."""
    for r in range(3):
        for c in range(3):
            rvw[i, r, c] = new[r, c]


@kernel
def _history_row(H, Hs, row, rvw, s):
    """``H[row], Hs[row] = rvw, s``, number by number."""
    for b in range(rvw.shape[0]):
        Hs[row, b] = s[b]
        for r in range(3):
            for c in range(3):
                H[row, b, r, c] = rvw[b, r, c]


@kernel(inline=True)
def init_state(n, width):
    """Fresh caches and loop state for a shot of ``n`` balls and ``width - n - 1`` table
    objects: ``(T, Q, LZ, PR, PM, PT, E, LS, LT)`` (see :func:`search.refresh`; ``E``: a scratch
    ball state)."""
    T = np.full((n, width), np.inf)
    Q = np.zeros((n, width), dtype=np.int64)
    LZ = np.zeros((n, width), dtype=np.bool_)
    PR = np.zeros((n, n, 3, 3))
    PM = np.zeros((n, n), dtype=np.int64)
    PT = np.zeros((n, n))
    LS = np.zeros(N_LS, dtype=np.int64)
    LS[LAST_A] = LS[LAST_B] = -2
    LS[STICK_KNOWN] = 0
    LT = np.zeros(N_LT)
    E = np.empty((1, 3, 3))
    return T, Q, LZ, PR, PM, PT, E, LS, LT


@kernel(inline=True)
def _resolve(rvw, s, bt, P, G, C, MP, kind, i, j, t_ev):
    """Resolve the event in place; returns OK or REFUSED."""
    if kind == STICK:
        strike(rvw[i], P[i, M_], P[i, R_], C[CUE_M], C[END_MASS], C[V0], C[PHI], C[THETA], C[A_], C[B_],
               MP[ENGLISH], MP[SQUIRT])
        s[i] = SLIDING
        bt[i] = t_ev
    elif kind == TRANSITION:
        new = resolve_transition(rvw[i], s[i], j)
        if new < 0:
            return REFUSED
        s[i] = new
    elif kind == BALL_BALL:
        code = resolve_ball_ball(rvw[i], s[i], P[i, R_], P[i, EB_], rvw[j], s[j], P[j, R_], P[j, EB_],
                                 MP[FRIC_A], MP[FRIC_B], MP[FRIC_C])
        if code != 0:
            return REFUSED
        s[i] = s[j] = SLIDING
        bt[i] = bt[j] = t_ev
    elif kind == POCKET:
        s[i] = resolve_pocket(rvw[i], G[j, 0], G[j, 1], G[j, 3])
        bt[i] = t_ev
    else:
        if kind == LINEAR:
            new, new_s, code = cushion.resolve_linear(rvw[i], s[i], P[i, R_], P[i, M_], P[i, FC_], P[i, EC_],
                                                      G[j, 3:6], G[j, 6:9], MP[OMEGA_LINEAR])
        else:
            new, new_s, code = cushion.resolve_circular(rvw[i], s[i], P[i, R_], P[i, M_], P[i, FC_], P[i, EC_],
                                                        G[j, 3:6], G[j, 2], MP[OMEGA_CIRCULAR])
        if code != cushion.OK:
            return REFUSED
        _copy_state(rvw, i, new)
        s[i] = new_s
        bt[i] = t_ev
    return OK


@kernel
def run(rvw, s, bt, P, G, cnt, C, MP, cue_i, max_events, T, Q, LZ, PR, PM, PT, E, LS, LT, LI, LF, H, Hs, history):
    """Run (or resume) the shot; returns one of :data:`FINISHED` ... :data:`REFUSED`.

    Compiled as a function of its own (not into :func:`run_tables`): the shot path that
    keeps histories calls it from Python, and both share it.

    ``rvw``, ``s``, ``bt``: the balls' states and clocks (updated in place); ``P`` their
    parameters; ``G``, ``cnt``: the table objects and their counts; ``C``, ``MP``: the
    cue's and the models' parameters; ``T`` ... ``LT``: from
    :func:`init_state`; ``LI``, ``LF``: the event log; ``H``, ``Hs``: the balls' states
    after each event (written only if ``history``)."""
    # the arguments as views that count no references (their caller holds them: see
    # jit.unowned); every slice and call below then skips numba's atomic counts
    rvw, s, bt, P, G, cnt, C, MP = (unowned(rvw), unowned(s), unowned(bt), unowned(P), unowned(G), unowned(cnt),
                                    unowned(C), unowned(MP))
    T, Q, LZ, PR, PM, PT, E, LS, LT = (unowned(T), unowned(Q), unowned(LZ), unowned(PR), unowned(PM),
                                       unowned(PT), unowned(E), unowned(LS), unowned(LT))
    LI, LF, H, Hs = unowned(LI), unowned(LF), unowned(H), unowned(Hs)
    n = rvw.shape[0]
    cand_i = np.empty((6, 2), dtype=np.int64)
    cand_t = np.empty(6)
    seq = LS[SEQ:SEQ + 1]
    calls = LS[CALLS:CALLS + 4]
    while True:
        k = LS[N_LOGGED]
        if k + 1 > LI.shape[0] or (history and LS[N_ROWS] + 2 > H.shape[0]):
            return LOG_FULL
        shot_t = LT[SHOT_T]
        refresh(rvw, s, bt, P, G, cnt, T, Q, LZ, PR, PM, PT, E, seq, calls, LS[LAST_A], LS[LAST_B], shot_t)
        if history:
            _history_row(H, Hs, LS[N_ROWS], rvw, s)
        LS[N_ROWS] += 1
        with_stick = shot_t == 0
        if with_stick and LS[STICK_KNOWN] == 0:
            LT[STICK_T] = 0.0 if C[V0] > 0 and not any_energy(rvw, P) else np.inf
            LS[STICK_KNOWN] = 1
        t_stick = LT[STICK_T] if LS[STICK_KNOWN] == 1 else np.inf
        status, kind, i, j, t_ev = next_event(rvw, s, bt, P, G, cnt, T, Q, LZ, PR, PM, PT, E, calls, cand_i, cand_t,
                                              with_stick,
                                              shot_t, t_stick)
        if status == DONE:
            return FINISHED
        if status != OK:
            return TIED if status == TIE else ANOMALOUS
        if kind == STICK:
            i, j = cue_i, -1
        elif kind >= CIRCULAR:
            j = j - n
        LI[k, KIND], LI[k, BALL_A], LI[k, OTHER] = kind, i, j
        LF[k, TIME] = t_ev
        _put(LI, LF, k, i, S_A0, T_A0, RVW_A0, rvw, s, bt)
        if kind == BALL_BALL:
            _put(LI, LF, k, j, S_B0, T_B0, RVW_B0, rvw, s, bt)
        if _resolve(rvw, s, bt, P, G, C, MP, kind, i, j, t_ev) != OK:
            return REFUSED
        _put(LI, LF, k, i, S_A1, T_A1, RVW_A1, rvw, s, bt)
        if kind == BALL_BALL:
            _put(LI, LF, k, j, S_B1, T_B1, RVW_B1, rvw, s, bt)
        else:  # no ball b: its columns zero (the log is not cleared beforehand)
            LI[k, S_B0] = LI[k, S_B1] = 0
            LF[k, T_B0] = LF[k, T_B1] = 0.0
            for c in range(RVW_B0, N_LF):
                LF[k, c] = 0.0
        LS[N_LOGGED] = k + 1
        LT[SHOT_T] = t_ev
        if max_events > 0 and LS[NUM_EVENTS] > max_events:  # pooltool stops every ball
            for b in range(n):
                for r in range(1, 3):
                    for c in range(3):
                        rvw[b, r, c] = 0.0
                s[b] = STATIONARY
            if history:
                _history_row(H, Hs, LS[N_ROWS], rvw, s)
            LS[N_ROWS] += 1
            return CAPPED
        LS[NUM_EVENTS] += 1
        if i == cue_i or (kind == BALL_BALL and j == cue_i):
            LS[STICK_KNOWN] = 0
        LS[LAST_A] = i
        LS[LAST_B] = j if kind == BALL_BALL else -1


NO_CUE = 6
"""What :func:`run_tables` reports for a table without its cue ball."""
STATUS, LOGGED, BALLS, FIRST_ROW, FIRST_NOTE, NOTES, KERNELS = range(7)
"""Columns of :func:`run_tables`' ``OUT``: the shot's status, its events logged, the balls
on its table, its first row in the log, its first note and its notes, and from
``KERNELS`` on the four kernel counts (``LS[CALLS:]``)."""
N_OUT = KERNELS + 4

# What run_tables notes of a shot for its judge, a row per fact in event order
# (NI: what, slot, pocket's row in G; NF: time, x, y).
FIRST, CUSHION, SUNK, PATH = range(4)
"""The cue ball's first contact with a ball (the other's slot, the time), a ball on a
cushion (its slot, the time), a ball pocketed (its slot, the pocket, the time), the cue
ball's (x, y) before an event of its own up to its first contact (that event
included)."""


@kernel
def _grown(A, rows, at_least):
    """``A`` with at least ``at_least`` rows (twice as many as before, or more), its first ``rows`` rows
    copied (number by number)."""
    B = np.empty((max(2 * A.shape[0], at_least), A.shape[1]), dtype=A.dtype)
    for k in range(rows):
        for c in range(A.shape[1]):
            B[k, c] = A[k, c]
    return B


@kernel(inline=True)
def _note(NI, NF, row, what, slot, pocket, t, x, y):
    NI[row, 0], NI[row, 1], NI[row, 2] = what, slot, pocket
    NF[row, 0], NF[row, 1], NF[row, 2] = t, x, y


@kernel
def _read_shot(LI, LF, top, K, cue_i, slot_of, s, rvw, XY, ON, b, NI, NF, at, XYF, PKF):
    """Shot ``b``'s notes from row ``at`` of ``NI``, ``NF`` (returns how many) and its
    table after it: ``XYF[b]``, ``PKF[b]`` (a ball pocketed, in its final state or by
    an event of a capped shot, at (0, 0))."""
    n = s.shape[0]
    sunk = np.zeros(n, dtype=np.bool_)
    first = False
    w = at
    for k in range(top, top + K):
        kind, a, o, t = LI[k, KIND], LI[k, BALL_A], LI[k, OTHER], LF[k, TIME]
        if not first:
            if a == cue_i:
                _note(NI, NF, w, PATH, -1, -1, 0.0, LF[k, RVW_A0], LF[k, RVW_A0 + 1])
                w += 1
            elif kind == BALL_BALL and o == cue_i:
                _note(NI, NF, w, PATH, -1, -1, 0.0, LF[k, RVW_B0], LF[k, RVW_B0 + 1])
                w += 1
        if kind == BALL_BALL:
            if not first and (a == cue_i or o == cue_i):
                first = True
                _note(NI, NF, w, FIRST, slot_of[o if a == cue_i else a], -1, t, 0.0, 0.0)
                w += 1
        elif kind == LINEAR or kind == CIRCULAR:
            _note(NI, NF, w, CUSHION, slot_of[a], -1, t, 0.0, 0.0)
            w += 1
        elif kind == POCKET:
            _note(NI, NF, w, SUNK, slot_of[a], o, t, 0.0, 0.0)
            sunk[a] = True
            w += 1
    m = 0
    for k in range(ON.shape[1]):
        if ON[b, k]:
            if s[m] == POCKETED or sunk[m]:
                XYF[b, k, 0] = XYF[b, k, 1] = 0.0
                PKF[b, k] = True
            else:
                XYF[b, k, 0], XYF[b, k, 1] = rvw[m, 0, 0], rvw[m, 0, 1]
                PKF[b, k] = False
            m += 1
        else:
            XYF[b, k, 0], XYF[b, k, 1] = XY[b, k, 0], XY[b, k, 1]
            PKF[b, k] = True
    return w - at


@kernel
def run_tables(XY, ON, P, G, cnt, C, MP, cue_slot, max_events, rows, RVW, S, XYF, PKF, OUT):
    """Every shot of a batch, each from a table at rest, in one call (no GIL); returns
    the log of every shot and the notes of its judge, ``(LI, LF, NI, NF)``.

    Shot ``b``: the balls of the slots ``k`` with ``ON[b, k]`` (in slot order) rest at
    ``(XY[b, k, 0], XY[b, k, 1], P[k, R])`` (pooltool's state of a ball placed on the
    cloth), with parameters ``P[k]``; the cue (``C[b]``) strikes the ball of slot
    ``cue_slot``. Its events are the ``OUT[b, LOGGED]`` rows of the log from
    ``OUT[b, FIRST_ROW]`` on, its notes (:data:`FIRST` ... :data:`PATH`) the
    ``OUT[b, NOTES]`` rows from ``OUT[b, FIRST_NOTE]``; its balls' final states go to
    ``RVW[b, :n]``, ``S[b, :n]``, the table after it to ``XYF[b]`` (every slot's x, y)
    and ``PKF[b]`` (pocketed: the slots off the table before and those pocketed), and
    ``OUT[b]`` gets its status (:data:`FINISHED` ... :data:`REFUSED`, :data:`NO_CUE`),
    balls and kernel counts. The shots' logs follow one another in one log of ``rows``
    rows at first, doubled whenever it fills (so a batch of short shots touches little
    memory, and no shot runs twice)."""
    n_shots, n_slots = ON.shape
    width = G.shape[0] + 1
    # run's arguments typed as its Python caller passes them (not as literals), so that
    # both call one compiled run
    no_history = np.bool_(False)
    LI = np.empty((max(rows, 1), N_LI), dtype=np.int64)
    LF = np.empty((max(rows, 1), N_LF))
    NI = np.empty((max(rows, 1), 3), dtype=np.int64)
    NF = np.empty((max(rows, 1), 3))
    top = 0
    notes = 0
    slot_of = np.empty(n_slots, dtype=np.int64)
    for b in range(n_shots):
        OUT[b, FIRST_ROW] = top
        OUT[b, FIRST_NOTE] = notes
        OUT[b, LOGGED] = OUT[b, NOTES] = 0
        n = 0
        cue_i = np.int64(-1)
        for k in range(n_slots):
            if ON[b, k]:
                if k == cue_slot:
                    cue_i = n
                slot_of[n] = k
                n += 1
        OUT[b, BALLS] = n
        if cue_i < 0:
            OUT[b, STATUS] = NO_CUE
            continue
        rvw = np.zeros((n, 3, 3))
        Pn = np.empty((n, P.shape[1]))
        m = 0
        for k in range(n_slots):
            if ON[b, k]:
                rvw[m, 0, 0] = XY[b, k, 0]
                rvw[m, 0, 1] = XY[b, k, 1]
                rvw[m, 0, 2] = P[k, R_]
                for c in range(P.shape[1]):
                    Pn[m, c] = P[k, c]
                m += 1
        s = np.zeros(n, dtype=np.int64)
        bt = np.zeros(n)
        T, Q, LZ, PR, PM, PT, E, LS, LT = init_state(n, n + width)
        H = np.empty((1, n, 3, 3))
        Hs = np.empty((1, n), dtype=np.int64)
        while True:
            status = run(rvw, s, bt, Pn, G, cnt, C[b], MP, cue_i, max_events, T, Q, LZ, PR, PM, PT, E, LS, LT,
                         LI[top:], LF[top:], H, Hs, no_history)
            if status != LOG_FULL:
                break
            LI = _grown(LI, top + LS[N_LOGGED], np.int64(0))  # the shot resumes where it stopped
            LF = _grown(LF, top + LS[N_LOGGED], np.int64(0))
        K = LS[N_LOGGED]
        for m in range(n):
            S[b, m] = s[m]
            for r in range(3):
                for c in range(3):
                    RVW[b, m, r, c] = rvw[m, r, c]
        OUT[b, STATUS] = status
        OUT[b, LOGGED] = K
        for c in range(4):
            OUT[b, KERNELS + c] = LS[CALLS + c]
        if status == FINISHED or status == CAPPED:
            if notes + 2 * K > NI.shape[0]:  # a note or two an event at most
                NI = _grown(NI, notes, notes + 2 * K)
                NF = _grown(NF, notes, notes + 2 * K)
            OUT[b, NOTES] = _read_shot(LI, LF, top, K, cue_i, slot_of, s, rvw, XY, ON, b, NI, NF, notes, XYF, PKF)
            notes += OUT[b, NOTES]
        top += K
    return LI, LF, NI, NF
