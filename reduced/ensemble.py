"""Many trimer trajectories at once: scipy's RK45, compiled, one trajectory per thread.

The kernel is a line-by-line port of scipy's ``RK45`` (Dormand–Prince 5(4), the same
initial-step rule, error norm, step-size controller and quartic dense output), so each
trajectory follows ``solve_ivp(method="RK45")`` with the same tolerances step for step,
and the results agree with it to round-off amplified by the dynamics. Every
trajectory carries its own parameters (ε, δ, k, γ, α), so a whole parameter sweep is a
single call. The paper integrates each trajectory with solve_ivp (rtol 1e-6,
atol 1e-9; app:methods); this does the same work some hundreds of times faster.

The same kernel integrates the extended model of reduced/extended.py (the trimer plus
its A1 singlets; with none it is the trimer's arithmetic exactly), which the extended
global fit (fitting/global_fit.py) integrates once per evaluation.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from .model import oscillator_acceleration

_C = np.array([0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1])
_A = np.array([
    [0, 0, 0, 0, 0],
    [1 / 5, 0, 0, 0, 0],
    [3 / 40, 9 / 40, 0, 0, 0],
    [44 / 45, -56 / 15, 32 / 9, 0, 0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]])
_B = np.array([35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
_E = np.array([-71 / 57600, 0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
_P = np.array([
    [1, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0, 0, 0, 0],
    [0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
    [0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
    [0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423]])

SUCCESS, TOO_SMALL_STEP, NOT_FINITE, MAX_STEPS = 0, 1, 2, 3


_acceleration = njit(cache=True)(oscillator_acceleration)   # the one equation of motion


@njit(cache=True, fastmath=False)
def _rhs(t, y, p, n, out):
    # y = (x_0 … x_{n−1}, z_0 … z_{m−1}, their velocities); p = (ε, δ, k, γ, α) and six
    # numbers per singlet z_s of reduced/extended.py: Ω², ε_z, g, h, δ′C_own, δ′C_nb
    eps, dlt, k, gam, alp = p[0], p[1], p[2], p[3], p[4]
    m = (p.size - 5) // 6
    dof = n + m
    for j in range(n):
        out[j] = y[dof + j]
        out[dof + j] = _acceleration(t, 2 * np.pi * j / n, y[j], y[dof + j], y[(j + 1) % n],
                                     y[(j + n - 1) % n], eps, dlt, k, gam, alp)
    if m == 0:
        return
    sum_c, sum_x, sum_x2, sum_x3, cx = 0.0, 0.0, 0.0, 0.0, 0.0    # cx = Σ_j c_j x_j
    for j in range(n):
        cj = np.cos(gam * t + 2 * np.pi * j / n)
        sum_c += cj
        sum_x += y[j]
        sum_x2 += y[j] * y[j]
        sum_x3 += y[j] * y[j] * y[j]
        cx += cj * y[j]
    for j in range(n):
        cj = np.cos(gam * t + 2 * np.pi * j / n)
        for s in range(m):
            g, h, c_own, c_nb = p[7 + 6 * s], p[8 + 6 * s], p[9 + 6 * s], p[10 + 6 * s]
            z = y[n + s]
            out[dof + j] -= (4 * g * z * y[j] * y[j] + (2 / 3) * h * z * z * y[j]
                             + z * (c_nb * sum_c + (c_own - c_nb) * cj))
    for s in range(m):
        w2, ez, g, h = p[5 + 6 * s], p[6 + 6 * s], p[7 + 6 * s], p[8 + 6 * s]
        c_own, c_nb = p[9 + 6 * s], p[10 + 6 * s]
        z = y[n + s]
        out[n + s] = y[dof + n + s]
        out[dof + n + s] = -(ez * y[dof + n + s] + w2 * z + (4 / 3) * g * sum_x3
                             + (2 / 3) * h * z * sum_x2 + c_nb * sum_c * sum_x
                             + (c_own - c_nb) * cx)


@njit(cache=True)
def _rms(v):
    s = 0.0
    for i in range(v.size):
        s += v[i] * v[i]
    return np.sqrt(s / v.size)


@njit(cache=True)
def _one(y0, p, n, t0, t1, t_eval, rtol, atol, max_steps, out, A, B, C, E, P):
    dim = y0.size
    K = np.zeros((7, dim))
    y = y0.copy()
    f = np.empty(dim)
    _rhs(t0, y, p, n, f)
    # select_initial_step (Hairer, Nørsett & Wanner II.4), order 4
    interval = abs(t1 - t0)
    scale = atol + np.abs(y) * rtol
    d0 = _rms(y / scale)
    d1 = _rms(f / scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, interval)
    f1 = np.empty(dim)
    _rhs(t0 + h0, y + h0 * f, p, n, f1)
    d2 = _rms((f1 - f) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1 / 5)
    h_abs = min(100 * h0, h1, interval)

    t = t0
    i_eval = 0
    n_eval = t_eval.size
    ytmp = np.empty(dim)
    y_new = np.empty(dim)
    f_new = np.empty(dim)
    steps = 0
    while t < t1:
        if steps >= max_steps:
            return MAX_STEPS, steps
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        if h_abs < min_step:
            h_abs = min_step
        accepted = False
        rejected = False
        while not accepted:
            if h_abs < min_step:
                return TOO_SMALL_STEP, steps
            t_new = t + h_abs
            if t_new - t1 > 0:
                t_new = t1
            h = t_new - t
            h_abs = abs(h)
            # rk_step
            for d in range(dim):
                K[0, d] = f[d]
            for s in range(1, 6):
                for d in range(dim):
                    acc = 0.0
                    for q in range(s):
                        acc += K[q, d] * A[s, q]
                    ytmp[d] = y[d] + acc * h
                _rhs(t + C[s] * h, ytmp, p, n, K[s])
            for d in range(dim):
                acc = 0.0
                for q in range(6):
                    acc += K[q, d] * B[q]
                y_new[d] = y[d] + h * acc
            _rhs(t + h, y_new, p, n, f_new)
            for d in range(dim):
                K[6, d] = f_new[d]
            # error norm
            s2 = 0.0
            for d in range(dim):
                acc = 0.0
                for q in range(7):
                    acc += K[q, d] * E[q]
                sc = atol + max(abs(y[d]), abs(y_new[d])) * rtol
                e = acc * h / sc
                s2 += e * e
            error_norm = np.sqrt(s2 / dim)
            if not np.isfinite(error_norm):
                return NOT_FINITE, steps
            if error_norm < 1:
                if error_norm == 0:
                    factor = 10.0
                else:
                    factor = min(10.0, 0.9 * error_norm ** -0.2)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                accepted = True
            else:
                h_abs *= max(0.2, 0.9 * error_norm ** -0.2)
                rejected = True
        # dense output on (t, t_new]: y_old + h Q p(x), Q = Kᵀ P
        while i_eval < n_eval and t_eval[i_eval] <= t_new:
            x = (t_eval[i_eval] - t) / h
            for d in range(dim):
                acc = 0.0
                xp = 1.0
                for o in range(4):
                    xp *= x
                    q = 0.0
                    for r in range(7):
                        q += K[r, d] * P[r, o]
                    acc += q * xp
                out[d, i_eval] = y[d] + h * acc
            i_eval += 1
        for d in range(dim):
            y[d] = y_new[d]
            f[d] = f_new[d]
        t = t_new
        steps += 1
    return SUCCESS, steps


@njit(parallel=True, cache=True)
def _ensemble(y0, params, n, t0, t1, t_eval, rtol, atol, max_steps, out, status, steps,
              A, B, C, E, P):
    for i in prange(y0.shape[0]):
        st, ns = _one(y0[i], params[i], n, t0, t1, t_eval, rtol, atol, max_steps, out[i],
                      A, B, C, E, P)
        status[i] = st
        steps[i] = ns


@dataclass
class EnsembleResult:
    """``y[i, :, m]`` is trajectory i at ``t[m]``; ``status`` 0 means success."""

    t: np.ndarray
    y: np.ndarray
    status: np.ndarray
    steps: np.ndarray

    @property
    def success(self) -> np.ndarray:
        """Whether each trajectory reached the end."""
        return self.status == SUCCESS


def _param_rows(params, m: int) -> tuple[np.ndarray, int, int]:
    """(rows, ring size n, degrees of freedom n + singlets) of one parameter set or one
    per trajectory (TrimerParams, or reduced.extended.ExtendedParams: anything with
    ``as_array``, ``n`` and ``dof``)."""
    if hasattr(params, "as_array"):
        params = [params] * m
    rows = [p.as_array() for p in params]
    shapes = {(p.n, getattr(p, "dof", p.n), len(r)) for p, r in zip(params, rows)}
    if len(rows) != m or len(shapes) != 1:
        raise ValueError("give one parameter set, or one per trajectory of a common shape")
    n, dof, _ = shapes.pop()
    return np.array(rows), n, dof


def integrate_ensemble(y0, params, t_span, t_eval, rtol: float = 1e-6, atol: float = 1e-9,
                       max_steps: int = 50_000_000) -> EnsembleResult:
    """Integrate eq:trimereomwithalpha (or the extended model) for every row of ``y0``.

    Parameters
    ----------
    y0
        Initial states, (m, 2N) (or (2N,) for one); (m, 2(N + singlets)) for the
        extended model, positions before velocities.
    params
        One :class:`~reduced.model.TrimerParams` (or
        :class:`~reduced.extended.ExtendedParams`) for all, or a sequence with one per
        trajectory.
    t_span
        (t0, t1), t1 > t0.
    t_eval
        Increasing output times inside ``t_span`` (dense output, as solve_ivp's).
    rtol, atol
        Tolerances of scipy's RK45 error control.
    """
    y0 = np.atleast_2d(np.asarray(y0, float))
    rows, n, dof = _param_rows(params, y0.shape[0])
    if y0.shape[1] != 2 * dof:
        raise ValueError(f"states must have 2N = {2 * dof} components, got {y0.shape[1]}")
    t0, t1 = map(float, t_span)
    if not t1 > t0:
        raise ValueError("t_span must increase")
    t_eval = np.ascontiguousarray(t_eval, float)
    if np.any(np.diff(t_eval) < 0) or t_eval[0] < t0 or t_eval[-1] > t1:
        raise ValueError("t_eval must increase and lie inside t_span")
    out = np.full((y0.shape[0], 2 * dof, t_eval.size), np.nan)
    status = np.zeros(y0.shape[0], np.int64)
    steps = np.zeros(y0.shape[0], np.int64)
    _ensemble(y0, rows, n, t0, t1, t_eval, float(rtol), float(atol), int(max_steps), out,
              status, steps, _A, _B, _C, _E, _P)
    return EnsembleResult(t_eval, out, status, steps)


def uniform_times(t0: float, t1: float, dt: float) -> np.ndarray:
    """t0, t0 + dt, … up to t1 (inclusive when it falls on the grid), never past t1."""
    n = int(np.floor((t1 - t0) / dt + 1e-9))
    return np.minimum(t0 + dt * np.arange(n + 1), t1)


def steady_amplitudes(result: EnsembleResult, window: float, n: int = 3) -> np.ndarray:
    """Max of each x_j over the last ``window`` time units (the paper's amplitude), (m, N)."""
    sel = result.t >= result.t[-1] - window
    return result.y[:, :n, sel].max(axis=2)
