"""A compiled Dormand-Prince 5(4) integrator with dense output and event location, for any compiled dynamics.

The method: the Dormand-Prince 5(4) pair with Hairer's 4th-order dense output (Hairer, Norsett
& Wanner, *Solving ODEs I*, sect. II.5 and II.6), adaptive steps, and event location by
Illinois regula falsi on the dense output to 1e-13 s (the method of
``scipy.integrate.solve_ivp``'s events, without Python between steps).

The dynamics and the events are compiled (``numba.njit``) functions ``f(t, y, m, p, out)``:
``y`` the state (n), ``m`` and ``p`` two float vectors the model defines (the reduced model:
its stage and its physical parameters), ``out`` the result (dy/dt, n values; or the event
functions, one per slot). They are arguments of :func:`solve`: numba compiles one solver per
pair of functions, with them inlined, so there is no call through a pointer per step. A model
calls it from one compiled function of its own kernel that names its pair
(:func:`chuteline.models._reduced_kernel.solve_stage`); that function, and with it the
specialised solver, is kept in numba's disk cache like any other.

Stores, rows of float arrays the caller allocates:

- dense output: one row per accepted step, ``[t_old, h, t_valid_end, rc (5 n)]``
  (:func:`dense_eval`, :func:`sample_dense`);
- recorded non-terminal events: one row per event, ``[t, slot, y (n)]``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: ``ctl`` of :func:`solve`: the interval and the tolerances.
C_T0, C_TEND, C_RTOL, C_ATOL, C_HMAX = range(5)
N_CTL = 5
#: rows of ``ev_spec`` (3, n_events): direction (+1 up, -1 down, 0 both), terminal (1/0), active (1/0)
E_DIR, E_TERM, E_ACTIVE = range(3)
#: columns of a dense-output row before its coefficients
D_T, D_H, D_TE, D_RC = 0, 1, 2, 3
#: columns of a recorded event's row before its state
H_T, H_SLOT, H_Y = 0, 1, 2
#: status returned by :func:`solve`
REACHED_END, TERMINAL_EVENT, FAILED = 0, 1, -1
#: sub-intervals of each accepted step on which the event functions are checked for a sign change
N_SUB = 4

_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
_A = np.zeros((7, 7))
_A[1, 0] = 1 / 5
_A[2, :2] = (3 / 40, 9 / 40)
_A[3, :3] = (44 / 45, -56 / 15, 32 / 9)
_A[4, :4] = (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729)
_A[5, :5] = (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656)
_A[6, :6] = (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84)
_E = np.array([71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40])
_D = np.array(
    [
        -12715105075 / 11282082432,
        0.0,
        87487479700 / 32700410799,
        -10690763975 / 1880347072,
        701980252875 / 199316789632,
        -1453857185 / 822651844,
        69997945 / 29380423,
    ]
)


def dense_columns(n_state: int) -> int:
    """Columns of a dense-output row for a state of n_state values."""
    return D_RC + 5 * n_state


@njit(cache=True)
def dense_eval(row: np.ndarray, t: float, out: np.ndarray) -> None:
    """Hairer's dense output of one stored step (4th order) at time t, into out (n)."""
    n = out.shape[0]
    th = (t - row[D_T]) / row[D_H]
    th1 = 1.0 - th
    for i in range(n):
        r0, r1, r2, r3, r4 = (row[D_RC + i], row[D_RC + n + i], row[D_RC + 2 * n + i], row[D_RC + 3 * n + i],
                              row[D_RC + 4 * n + i])  # fmt: skip
        out[i] = r0 + th * (r1 + th1 * (r2 + th * (r3 + th1 * r4)))


@njit(cache=True)
def sample_dense(dense: np.ndarray, times: np.ndarray, out: np.ndarray) -> None:
    """Evaluate the stored steps ``dense`` (one segment's rows) at sorted times, into out (len(times), n)."""
    j = 0
    m = dense.shape[0]
    for q in range(times.shape[0]):
        tq = times[q]
        while j < m - 1 and tq > dense[j, D_TE]:
            j += 1
        dense_eval(dense[j], tq, out[q])


@njit(cache=True)
def _initial_step(y: np.ndarray, k0: np.ndarray, ctl: np.ndarray) -> float:
    """Hairer's simple estimate of the first step, s."""
    n = y.shape[0]
    sc0 = 0.0
    sc1 = 0.0
    for i in range(n):
        sc = ctl[C_ATOL] + ctl[C_RTOL] * abs(y[i])
        sc0 += (y[i] / sc) ** 2
        sc1 += (k0[i] / sc) ** 2
    d0 = math.sqrt(sc0 / n)
    d1 = math.sqrt(sc1 / n)
    h = 0.01 * d0 / d1 if (d0 > 1e-5 and d1 > 1e-5) else 1e-6
    return min(h, ctl[C_HMAX], ctl[C_TEND] - ctl[C_T0])


@njit(cache=True, inline="always")
def _step(rhs, t: float, h: float, y: np.ndarray, k: np.ndarray, m, p, ctl, ynew: np.ndarray) -> float:
    """One Dormand-Prince step from (t, y) with k[0] = f(t, y): fills k[1:7], ynew (k[7]: scratch);
    returns the error norm."""
    n = y.shape[0]
    ytmp = k[7]
    for s in range(1, 7):
        for i in range(n):
            acc = y[i]
            for j in range(s):
                acc += h * _A[s, j] * k[j, i]
            ytmp[i] = acc
        rhs(t + _C[s] * h, ytmp, m, p, k[s])
    for i in range(n):
        ynew[i] = ytmp[i]  # stage 7 argument is the 5th-order solution (FSAL)
    err = 0.0
    for i in range(n):
        e = 0.0
        for j in range(7):
            e += _E[j] * k[j, i]
        sc = ctl[C_ATOL] + ctl[C_RTOL] * max(abs(y[i]), abs(ynew[i]))
        err += (h * e / sc) ** 2
    return math.sqrt(err / n)


@njit(cache=True)
def _dense_row(t: float, h: float, y: np.ndarray, ynew: np.ndarray, k: np.ndarray, row: np.ndarray) -> None:
    """The accepted step's dense-output row (t_old, h, t + h, coefficients)."""
    n = y.shape[0]
    row[D_T] = t
    row[D_H] = h
    row[D_TE] = t + h
    for i in range(n):
        dy = ynew[i] - y[i]
        bspl = h * k[0, i] - dy
        row[D_RC + i] = y[i]
        row[D_RC + n + i] = dy
        row[D_RC + 2 * n + i] = bspl
        row[D_RC + 3 * n + i] = dy - h * k[6, i] - bspl
        acc = 0.0
        for j in range(7):
            acc += _D[j] * k[j, i]
        row[D_RC + 4 * n + i] = h * acc


@njit(cache=True)
def _first_bracket(g_sub: np.ndarray, e: int, direction: float) -> int:
    """The first sub-interval of the step across which event e changes sign in its direction (-1: none)."""
    for j in range(g_sub.shape[0] - 1):
        g0, g1 = g_sub[j, e], g_sub[j + 1, e]
        up = g0 <= 0.0 and g1 >= 0.0 and g1 != g0
        down = g0 >= 0.0 and g1 <= 0.0 and g1 != g0
        if (direction > 0 and up) or (direction < 0 and down) or (direction == 0 and (up or down)):
            return j
    return -1


@njit(cache=True, inline="always")
def _locate(events, row, a_t: float, b_t: float, ga: float, gb: float, e: int, m, p, n_ev: int) -> float:
    """Illinois regula falsi for event e on the step's dense output, in [a_t, b_t] (bisection once it stalls)."""
    n = (row.shape[0] - D_RC) // 5
    ymid = np.empty(n)
    g_mid = np.empty(n_ev)
    side = 0
    tr = b_t
    for _it in range(100):
        if gb == ga:
            tr = 0.5 * (a_t + b_t)
        else:
            tr = (a_t * gb - b_t * ga) / (gb - ga)
        # bisection once Illinois stalls (a bracket whose g dips before it crosses, as when a
        # light line leaves contact just as drag brings it back)
        if _it >= 20 or not (a_t < tr < b_t):
            tr = 0.5 * (a_t + b_t)
        dense_eval(row, tr, ymid)
        events(tr, ymid, m, p, g_mid)
        gm = g_mid[e]
        if gm == 0.0 or b_t - a_t < 1e-13:
            break
        if (gm > 0.0) == (gb > 0.0):
            b_t, gb = tr, gm
            if side == -1:
                ga *= 0.5
            side = -1
        else:
            a_t, ga = tr, gm
            if side == 1:
                gb *= 0.5
            side = 1
    return tr


@njit(cache=True, inline="always")
def _step_events(events, row, g_sub, m, p, ev_spec, hits, n_hits: int) -> tuple[float, int, int]:
    """Events within one accepted step: records the non-terminal ones; returns (t, slot) of the
    earliest terminal one (inf, -1: none) and the new count of recorded events."""
    n = (row.shape[0] - D_RC) // 5
    n_ev = ev_spec.shape[1]
    t, h = row[D_T], row[D_H]
    t_hit = math.inf
    slot = -1
    for e in range(n_ev):
        if ev_spec[E_ACTIVE, e] == 0.0:
            continue
        j_hit = _first_bracket(g_sub, e, ev_spec[E_DIR, e])
        if j_hit < 0:
            continue
        a_t = t + h * j_hit / N_SUB
        b_t = t + h * (j_hit + 1) / N_SUB if j_hit + 1 < N_SUB else row[D_TE]
        tr = _locate(events, row, a_t, b_t, g_sub[j_hit, e], g_sub[j_hit + 1, e], e, m, p, n_ev)
        if ev_spec[E_TERM, e] != 0.0:
            if tr < t_hit:
                t_hit = tr
                slot = e
        elif n_hits < hits.shape[0]:
            hits[n_hits, H_T] = tr
            hits[n_hits, H_SLOT] = e
            dense_eval(row, tr, hits[n_hits, H_Y : H_Y + n])
            n_hits += 1
    return t_hit, slot, n_hits


@njit(cache=True, inline="always")
def _sub_events(events, row, g_old, g_new, m, p, g_sub, ymid) -> None:
    """Event functions at the step's ends and N_SUB - 1 interior points of its dense output, so
    that a function that dips through zero and back within one step is still bracketed."""
    t, h = row[D_T], row[D_H]
    g_sub[0, :] = g_old
    g_sub[N_SUB, :] = g_new
    for j in range(1, N_SUB):
        dense_eval(row, t + h * j / N_SUB, ymid)
        events(t + h * j / N_SUB, ymid, m, p, g_sub[j])


@njit(cache=True, inline="always")
def solve(rhs, events, y, m, p, ctl, ev_spec, dense, n_dense, hits):
    """Integrate dy/dt = rhs(t, y, m, p) from ctl's t0 until its t_end or the first terminal event.

    ``y`` holds the initial state on entry and the final one (at t_end or the event) on return.
    Accepted steps are stored in ``dense`` from row ``n_dense`` on, non-terminal events in
    ``hits``; ``ev_spec`` gives each event slot's direction, terminal flag and activity.
    Returns (status, t, slot, n_dense, n_hits): status :data:`REACHED_END`,
    :data:`TERMINAL_EVENT` (slot: which) or :data:`FAILED` (step underflow, store full).
    """
    n = y.shape[0]
    n_ev = ev_spec.shape[1]
    t, t_end = ctl[C_T0], ctl[C_TEND]
    k = np.zeros((8, n))
    ynew = np.empty(n)
    ymid = np.empty(n)
    g_old = np.empty(n_ev)
    g_new = np.empty(n_ev)
    g_sub = np.empty((N_SUB + 1, n_ev))
    events(t, y, m, p, g_old)
    rhs(t, y, m, p, k[0])
    h = _initial_step(y, k[0], ctl)
    n_hits = 0
    while True:
        if t_end - t <= 1e-15 * max(1.0, abs(t_end)):
            return REACHED_END, t, -1, n_dense, n_hits
        if h > t_end - t:
            h = t_end - t
        if h < 1e-14 or n_dense >= dense.shape[0]:
            return FAILED, t, -1, n_dense, n_hits
        err = _step(rhs, t, h, y, k, m, p, ctl, ynew)
        if err > 1.0:
            h *= max(0.2, 0.9 * err**-0.2)
            continue
        row = dense[n_dense]
        _dense_row(t, h, y, ynew, k, row)
        events(t + h, ynew, m, p, g_new)
        _sub_events(events, row, g_old, g_new, m, p, g_sub, ymid)
        t_hit, slot, n_hits = _step_events(events, row, g_sub, m, p, ev_spec, hits, n_hits)
        n_dense += 1
        if slot >= 0:
            # drop recorded non-terminal events after the terminal one
            while n_hits > 0 and hits[n_hits - 1, H_T] > t_hit:
                n_hits -= 1
            row[D_TE] = t_hit  # the interpolant is valid up to the event only
            dense_eval(row, t_hit, y)
            return TERMINAL_EVENT, t_hit, slot, n_dense, n_hits
        t_new = t + h
        fac = 0.9 * err**-0.2 if err > 0 else 5.0
        h = h * min(5.0, max(0.2, fac))
        h = min(h, ctl[C_HMAX])
        t = t_new
        y[:] = ynew
        k[0, :] = k[6, :]
        g_old[:] = g_new


@njit(cache=True)
def sample_segments(dense: np.ndarray, seg_t: np.ndarray, seg_rows: np.ndarray, times: np.ndarray, out: np.ndarray,
                    seg_of: np.ndarray) -> None:  # fmt: skip
    """Evaluate a run of several segments at sorted times, into out (len(times), n).

    Segment j spans [seg_t[j, 0], seg_t[j, 1]] and its steps are the rows seg_rows[j, 0] to
    seg_rows[j, 1] - 1 of ``dense``; segments are in time order. A time belongs to the last
    segment that starts at or before it (the later segment wins at a switch), or to the first;
    it is clipped into its segment's span. seg_of[q] receives time q's segment.
    """
    n_seg = seg_t.shape[0]
    j = 0
    r = seg_rows[0, 0]
    for q in range(times.shape[0]):
        tq = times[q]
        while j < n_seg - 1 and seg_t[j + 1, 0] <= tq:
            j += 1
            r = seg_rows[j, 0]
        tc = min(max(tq, seg_t[j, 0]), seg_t[j, 1])
        last = seg_rows[j, 1] - 1
        while r < last and tc > dense[r, D_TE]:
            r += 1
        dense_eval(dense[r], tc, out[q])
        seg_of[q] = j
