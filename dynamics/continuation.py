"""Pseudo-arclength continuation of R(u, p) = 0 in a parameter p, with folds and stability.

Written once for any residual: the shooting map of periodic orbits
(:mod:`dynamics.periodic`), or the right-hand side of an autonomous slow flow (its
equilibria). Each step predicts along the branch tangent, corrects with Newton on
R(u, p) = 0 plus the arclength condition (chord iterations with the Jacobian of the last
point; refreshed once if they stall; the step is halved if that fails too), then takes
the exact Jacobian at the new point, which gives the next tangent and the stability.

Unknowns are scaled (u by its size at the start, p by the span asked for), so the
arclength weighs the state and the parameter alike. A fold is where dp/ds changes sign;
a bifurcation where the stability changes, with the multiplier (or eigenvalue) that
crossed.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class BranchPoint:
    """One converged point of a branch."""

    parameter: float
    u: np.ndarray
    stable: bool | None
    spectrum: np.ndarray | None      # Floquet multipliers (orbits) or eigenvalues (equilibria)
    dp_ds: float
    iterations: int


@dataclass
class Branch:
    """The points of a branch in the order they were found, and what happened on it."""

    points: list = field(default_factory=list)
    folds: list = field(default_factory=list)          # parameter values
    bifurcations: list = field(default_factory=list)   # {"parameter", "crossing"}
    stop_reason: str = ""

    @property
    def parameters(self) -> np.ndarray:
        """p of every point."""
        return np.array([p.parameter for p in self.points])


@dataclass(frozen=True)
class ContinuationSettings:
    """Step sizes (in scaled arclength), tolerances and limits of :func:`continue_branch`."""

    ds: float = 0.02
    ds_min: float = 1e-4
    ds_max: float = 0.1
    tol: float = 1e-9
    max_points: int = 400
    max_corrections: int = 6


def _augmented(r_u, r_p, t_u, t_p):
    return np.block([[r_u, r_p[:, None]], [t_u[None, :], np.array([[t_p]])]])


def _tangent(r_u, r_p, previous):
    """Unit tangent (du, dp) of the branch in scaled unknowns, continuing ``previous``."""
    rhs = np.zeros(len(r_p) + 1)
    rhs[-1] = 1.0
    t = np.linalg.solve(_augmented(r_u, r_p, previous[:-1], previous[-1]), rhs)
    t /= np.linalg.norm(t)
    return t if t @ previous >= 0 else -t


def continue_branch(residual, u0, p0: float, p_end: float, stability=None, stop=None,
                    settings: ContinuationSettings = ContinuationSettings(),
                    bounds=None) -> Branch:
    """Follow R(u, p) = 0 from (u0, p0) towards p_end.

    Parameters
    ----------
    residual
        ``residual(u, p, jacobian) -> (R, ∂R/∂u or None)``.
    u0, p0
        A point on (or near) the branch: it is corrected at fixed p first.
    p_end
        Where to go; the branch may turn back at a fold, and is followed on until it
        leaves ``bounds`` (default [min(p0, p_end), max(p0, p_end)]) or ``max_points``.
    stability
        ``stability(u, p, ∂R/∂u) -> (stable, spectrum)`` at each point.
    stop
        ``stop(u, p, u_previous, p_previous) -> str`` (non-empty: why to stop, e.g. the
        branch passed through the zero state).
    """
    s = settings
    lo, hi = bounds if bounds is not None else (min(p0, p_end), max(p0, p_end))
    su, sp = max(np.abs(u0).max(), 1e-300), max(hi - lo, 1e-300)
    to_x = lambda u, p: np.concatenate([u / su, [p / sp]])  # noqa: E731

    def res_x(x, jac):
        r, j = residual(x[:-1] * su, x[-1] * sp, jac)
        return r, (None if j is None else j * su)

    def r_p(x, r):
        h = 1e-6 * max(abs(x[-1]), 1.0)
        r2, _ = res_x(np.concatenate([x[:-1], [x[-1] + h]]), False)
        return (r2 - r) / h

    x = _correct_fixed_p(res_x, to_x(np.asarray(u0, float), p0), s)
    r, j = res_x(x, True)
    t = _tangent(j, r_p(x, r), np.concatenate([np.zeros(len(x) - 1), [np.sign(p_end - p0) or 1.0]]))
    branch, ds = Branch(), s.ds
    _record(branch, x, su, sp, t, j, stability, 0)
    fresh = False       # once the last point's Jacobian fails as a chord, start afresh
    while len(branch.points) < s.max_points:
        try:
            with np.errstate(over="ignore", invalid="ignore"):
                new = _step(res_x, r_p, x, t, j, ds, s, fresh)
        except (RuntimeError, FloatingPointError, np.linalg.LinAlgError):
            new = None            # a predictor far off the branch: its flow failed
        if new is None:
            ds /= 2
            if ds < s.ds_min:
                branch.stop_reason = f"the corrector failed at step {ds * 2:.2g}"
                return branch
            continue
        x_new, its, fresh = new
        try:
            r, j = res_x(x_new, True)
        except RuntimeError:
            ds /= 2
            continue
        t_new = _tangent(j, r_p(x_new, r), t)
        if np.sign(t_new[-1]) != np.sign(t[-1]) and t[-1] != 0:
            branch.folds.append(_fold(x[-1], t[-1], x_new[-1], t_new[-1], ds) * sp)
        x_prev, x, t = x, x_new, t_new
        _record(branch, x, su, sp, t, j, stability, its)
        ds = min(ds * 1.5, s.ds_max) if its <= 4 else ds
        p = x[-1] * sp
        why = stop(x[:-1] * su, p, x_prev[:-1] * su, x_prev[-1] * sp) if stop else ""
        if why or not lo - 1e-12 * sp <= p <= hi + 1e-12 * sp:
            branch.stop_reason = why or "left the parameter range"
            return branch
    branch.stop_reason = "max_points"
    return branch


def _fold(p0, m0, p1, m1, h) -> float:
    """Where p(s) turns, from p and dp/ds at both ends of a step of length h: the
    stationary point of the cubic Hermite interpolant (exact to O(h³) at a fold)."""
    a, b, c = 3 * (m0 + m1) * h - 6 * (p1 - p0), 6 * (p1 - p0) - (4 * m0 + 2 * m1) * h, m0 * h
    # dp/dσ for σ in [0, 1] is a σ² + b σ + c; its root in [0, 1] is the fold
    roots = np.roots([a, b, c]) if abs(a) > 1e-300 else np.array([-c / b])
    sig = [r.real for r in np.atleast_1d(roots) if abs(r.imag) < 1e-12 and -1e-9 <= r.real <= 1 + 1e-9]
    if not sig:
        return float(0.5 * (p0 + p1))
    g = sig[0]
    h00, h10, h01, h11 = 2 * g**3 - 3 * g**2 + 1, g**3 - 2 * g**2 + g, -2 * g**3 + 3 * g**2, g**3 - g**2
    return float(h00 * p0 + h10 * h * m0 + h01 * p1 + h11 * h * m1)


def _correct_fixed_p(res_x, x, s):
    for _ in range(20):
        r, j = res_x(x, True)
        du = np.linalg.solve(j, -r)
        x = np.concatenate([x[:-1] + du, x[-1:]])
        if np.linalg.norm(du) <= s.tol * max(np.linalg.norm(x[:-1]), 1e-300):
            return x
    raise RuntimeError("the start of the branch did not converge")


def _step(res_x, r_p, x, t, j, ds, s, fresh: bool = False):
    """Predictor and chord corrector: (converged x, iterations, whether the chord needed
    a fresh Jacobian) or None. ``fresh`` takes the Jacobian at the predictor at once."""
    pred = x + ds * t
    y = pred.copy()
    jac_u, refreshed, rp = j, fresh, None
    if fresh:
        _, jac_u = res_x(y, True)
    for it in range(1, 2 * s.max_corrections + 1):
        r, _ = res_x(y, False)
        if rp is None:
            rp = r_p(y, r)
        a = _augmented(jac_u, rp, t[:-1], t[-1])
        dy = np.linalg.solve(a, -np.concatenate([r, [t @ (y - pred)]]))
        y = y + dy
        if not np.all(np.isfinite(y)):
            return None
        if np.linalg.norm(dy) <= s.tol * max(np.linalg.norm(y), 1e-300):
            return y, it, refreshed
        if it == s.max_corrections and not refreshed:   # stalled: the exact Jacobian here
            _, jac_u = res_x(y, True)
            rp, refreshed = r_p(y, res_x(y, False)[0]), True
    return None


def _record(branch, x, su, sp, t, j, stability, its):
    u, p = x[:-1] * su, x[-1] * sp
    stable, spectrum = stability(u, p, j / su) if stability else (None, None)
    if branch.points and stable is not None and branch.points[-1].stable is not None \
            and stable != branch.points[-1].stable:
        # the multiplier that crossed: the largest on the unstable side of the change
        unstable = branch.points[-1].spectrum if stable else spectrum
        crossing = unstable[np.argmax(np.abs(unstable))] if unstable is not None else None
        branch.bifurcations.append({"parameter": float(0.5 * (p + branch.points[-1].parameter)),
                                    "crossing": crossing})
    branch.points.append(BranchPoint(float(p), u, stable, spectrum, float(t[-1]), its))
