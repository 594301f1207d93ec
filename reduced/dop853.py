"""One ring trajectory by scipy's DOP853 (Dormand–Prince 8(5,3)), compiled.

A line-by-line port of ``scipy.integrate.DOP853``: its coefficient tables (taken from
scipy, their one home), initial-step rule, combined 5th/3rd-order error norm, step-size
controller and 7th-order dense output with its three extra stages (computed only for the
steps that hold an output time, as solve_ivp does). At the tight tolerances of a global
fit (fitting/global_fit.py, rtol 1e-9) it takes ~3.5 times fewer right-hand-side
evaluations than RK45 for a smaller error: measured on the extended trimer over a 30 µs
trace, 132,089 evaluations at an error of 1.6e-9 against RK45's 477,164 at 5.0e-9.
"""
import numpy as np
from numba import njit
# the Butcher and dense-output tables of scipy's DOP853 (Hairer's), not retyped here
from scipy.integrate._ivp import dop853_coefficients as _tables

from .ring_rhs import (MAX_STEPS, NOT_FINITE, SUCCESS, TOO_SMALL_STEP, initial_step, ring_rhs,
                       step_factor)

N_STAGES = _tables.N_STAGES                     # 12
DOP853_TABLES = (np.ascontiguousarray(_tables.A), np.ascontiguousarray(_tables.B),
                 np.ascontiguousarray(_tables.C), np.ascontiguousarray(_tables.E3),
                 np.ascontiguousarray(_tables.E5), np.ascontiguousarray(_tables.D))
"""(A, B, C, E3, E5, D) as the kernel takes them."""


@njit(cache=True)
def _combine(K, row, s, y, h, out):
    # out = y + h Σ_{q<s} row[q] K[q]
    for d in range(y.size):
        acc = 0.0
        for q in range(s):
            acc += K[q, d] * row[q]
        out[d] = y[d] + acc * h


@njit(cache=True)
def _error_norm(K, E3, E5, h, y, y_new, rtol, atol):
    # scipy's DOP853._estimate_error_norm
    e5, e3 = 0.0, 0.0
    for d in range(y.size):
        a5, a3 = 0.0, 0.0
        for q in range(N_STAGES + 1):
            a5 += K[q, d] * E5[q]
            a3 += K[q, d] * E3[q]
        sc = atol + max(abs(y[d]), abs(y_new[d])) * rtol
        e5 += (a5 / sc) ** 2
        e3 += (a3 / sc) ** 2
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / np.sqrt((e5 + 0.01 * e3) * y.size)


@njit(cache=True)
def _dense(K, A, C, D, p, n, t, h, y, y_new, f_old, f_new, ytmp, F):
    # the three extra stages and the interpolant's coefficients F (scipy's
    # DOP853._dense_output_impl)
    for s in range(N_STAGES + 1, K.shape[0]):
        _combine(K, A[s], s, y, h, ytmp)
        ring_rhs(t + C[s] * h, ytmp, p, n, K[s])
    for d in range(y.size):
        dy = y_new[d] - y[d]
        F[0, d] = dy
        F[1, d] = h * f_old[d] - dy
        F[2, d] = 2 * dy - h * (f_new[d] + f_old[d])
        for i in range(D.shape[0]):
            acc = 0.0
            for q in range(K.shape[0]):
                acc += D[i, q] * K[q, d]
            F[3 + i, d] = h * acc


@njit(cache=True)
def dop853_trajectory(y0, p, n, t0, t1, t_eval, rtol, atol, max_steps, out,
                      A, B, C, E3, E5, D):
    """Integrate ``ring_rhs`` from ``t0`` to ``t1`` into ``out[:, i]`` at ``t_eval``;
    returns (status, accepted steps). Tables as :data:`DOP853_TABLES`."""
    dim = y0.size
    K = np.zeros((A.shape[0], dim))
    F = np.zeros((3 + D.shape[0], dim))
    y, y_new, f, ytmp = y0.copy(), np.empty(dim), np.empty(dim), np.empty(dim)
    ring_rhs(t0, y, p, n, f)
    h_abs = initial_step(t0, y, f, p, n, t1, rtol, atol, 7)
    t, i_eval, steps = t0, 0, 0
    while t < t1:
        if steps >= max_steps:
            return MAX_STEPS, steps
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        h_abs = max(h_abs, min_step)
        accepted, rejected = False, False
        while not accepted:
            if h_abs < min_step:
                return TOO_SMALL_STEP, steps
            t_new = min(t + h_abs, t1)
            h = t_new - t
            h_abs = abs(h)
            K[0] = f
            for s in range(1, N_STAGES):
                _combine(K, A[s], s, y, h, ytmp)
                ring_rhs(t + C[s] * h, ytmp, p, n, K[s])
            _combine(K, B, N_STAGES, y, h, y_new)
            ring_rhs(t + h, y_new, p, n, K[N_STAGES])
            error_norm = _error_norm(K, E3, E5, h, y, y_new, rtol, atol)
            if not np.isfinite(error_norm):
                return NOT_FINITE, steps
            accepted, factor = step_factor(error_norm, -0.125, rejected)
            h_abs *= factor
            rejected = not accepted
        if i_eval < t_eval.size and t_eval[i_eval] <= t_new:
            _dense(K, A, C, D, p, n, t, h, y, y_new, f, K[N_STAGES], ytmp, F)
        while i_eval < t_eval.size and t_eval[i_eval] <= t_new:
            x = (t_eval[i_eval] - t) / h
            for d in range(dim):
                acc = 0.0
                for i in range(F.shape[0]):        # scipy's Dop853DenseOutput
                    acc += F[F.shape[0] - 1 - i, d]
                    acc *= x if i % 2 == 0 else 1 - x
                out[d, i_eval] = y[d] + acc
            i_eval += 1
        for d in range(dim):
            y[d] = y_new[d]
            f[d] = K[N_STAGES, d]
        t = t_new
        steps += 1
    return SUCCESS, steps
