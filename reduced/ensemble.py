"""Many ring trajectories at once: scipy's RK45 or DOP853, compiled, one per thread.

The kernel is a line-by-line port of scipy's ``RK45`` (Dormand–Prince 5(4), the same
initial-step rule, error norm, step-size controller and quartic dense output), so each
trajectory follows ``solve_ivp(method="RK45")`` with the same tolerances step for step,
and the results agree with it to round-off amplified by the dynamics. Every
trajectory carries its own parameters (ε, δ, k, γ, α), so a whole parameter sweep is a
single call. The paper integrates each trajectory with solve_ivp (rtol 1e-6,
atol 1e-9; app:methods); this does the same work some hundreds of times faster.

The same kernel integrates the extended model of reduced/extended.py (the trimer plus
its A1 singlets; with none it is the trimer's arithmetic exactly), which the extended
global fit (fitting/global_fit.py) integrates once per evaluation, there with
``method="DOP853"`` (the port of scipy's DOP853 in reduced/dop853.py).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from .dop853 import DOP853_TABLES, dop853_trajectory
from .ring_rhs import (MAX_STEPS, NOT_FINITE, SUCCESS, TOO_SMALL_STEP, initial_step, ring_rhs,
                       step_factor)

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


@njit(cache=True)
def _one(y0, p, n, t0, t1, t_eval, rtol, atol, max_steps, out, A, B, C, E, P):
    dim = y0.size
    K = np.zeros((7, dim))
    y = y0.copy()
    f = np.empty(dim)
    ring_rhs(t0, y, p, n, f)
    h_abs = initial_step(t0, y, f, p, n, t1, rtol, atol, 4)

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
                ring_rhs(t + C[s] * h, ytmp, p, n, K[s])
            for d in range(dim):
                acc = 0.0
                for q in range(6):
                    acc += K[q, d] * B[q]
                y_new[d] = y[d] + h * acc
            ring_rhs(t + h, y_new, p, n, f_new)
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
            accepted, factor = step_factor(error_norm, -0.2, rejected)
            h_abs *= factor
            rejected = not accepted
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
              dop853, A, B, C, E, P, A8, B8, C8, E3, E5, D8):
    for i in prange(y0.shape[0]):
        if dop853:
            st, ns = dop853_trajectory(y0[i], params[i], n, t0, t1, t_eval, rtol, atol,
                                       max_steps, out[i], A8, B8, C8, E3, E5, D8)
        else:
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
                       max_steps: int = 50_000_000, method: str = "RK45") -> EnsembleResult:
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
        Tolerances of the error control.
    method
        "RK45" (the paper's, the default) or "DOP853" (reduced/dop853.py: far fewer
        steps at tight tolerances), each as solve_ivp's method of that name.
    """
    if method not in ("RK45", "DOP853"):
        raise ValueError(f"method must be 'RK45' or 'DOP853', not {method!r}")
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
              status, steps, method == "DOP853", _A, _B, _C, _E, _P, *DOP853_TABLES)
    return EnsembleResult(t_eval, out, status, steps)


def uniform_times(t0: float, t1: float, dt: float) -> np.ndarray:
    """t0, t0 + dt, … up to t1 (inclusive when it falls on the grid), never past t1."""
    n = int(np.floor((t1 - t0) / dt + 1e-9))
    return np.minimum(t0 + dt * np.arange(n + 1), t1)


def steady_amplitudes(result: EnsembleResult, window: float, n: int = 3) -> np.ndarray:
    """Max of each x_j over the last ``window`` time units (the paper's amplitude), (m, N)."""
    sel = result.t >= result.t[-1] - window
    return result.y[:, :n, sel].max(axis=2)
