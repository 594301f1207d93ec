"""Folds of periodic orbits in two parameters, and the zero state's threshold, as branch
problems of the one continuation engine (:func:`dynamics.continuation.continue_branch`).

A fold (limit point) of the orbits F(z; p, q) = G(z) − z = 0 of a shooting problem
(:mod:`dynamics.periodic`, G the reduced map) is where J = ∂F/∂z is singular. The
**minimally augmented** formulation (Govaerts, *Numerical Methods for Bifurcations of
Dynamical Equilibria*, 2000, §4.1; BifurcationKit's ``MinAug``) adds one scalar to the
orbit problem: g(z, p, q) from the bordered system of its own Jacobian,

    [J  b] [v]   [0]        [Jᵀ c] [w]   [0]
    [cᵀ 0] [g] = [1],       [bᵀ 0] [g] = [1],

which vanishes exactly where J is singular (b, c approximate the left and right null
vectors and are updated at every point), with g_x = −wᵀ J_x v for any unknown x. The fold
curve is (z, p, q) with F = 0, g = 0, followed in q (:class:`FoldCurve`: u = (z, p)).
Why minimally and not standard augmented (z, v, p with J v = 0, ⟨c, v⟩ = 1): n + 2
unknowns instead of 2n + 2, and its Jacobian needs J's derivative along v only, not along
every column of a 2n-block; g_z = −wᵀ ∂_v J (second derivatives are symmetric) is one
variational flow started at z + h v, g_p and g_q flows of one direction each.

The threshold (the tongue's edge, where the zero state turns unstable to the orbit that
is born there) is the same g on the zero state: the curve (p, q) with g(0; p, q) = 0
(``zero_state=True``). On a symmetry-reduced map (the chiral orbit, G = S⁻¹φ over T/2N)
g vanishes where the chiral multiplier μ = 1: the chiral branch's birth and folds, not
the symmetry-breaking crossings μ^{2N} = 1, μ ≠ 1.
"""
from __future__ import annotations

import numpy as np
from scipy.linalg import lu_factor, lu_solve

from .bounds import NotConverged
from .periodic import shoot


def null_borders(jac: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(b, c): the left and right singular vectors of J's smallest singular value, the
    borders that keep the bordered matrix regular near a fold."""
    u, _, vt = np.linalg.svd(jac)
    return u[:, -1], vt[-1]


def bordered(jac: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple:
    """(g, v, w) of the bordered systems above: g = 0 exactly where J is singular, v and w
    its right and left null vectors there."""
    n = len(b)
    m = np.zeros((n + 1, n + 1))
    m[:n, :n], m[:n, n], m[n, :n] = jac, b, c
    lu = lu_factor(m)
    e = np.zeros(n + 1)
    e[n] = 1.0
    x, y = lu_solve(lu, e), lu_solve(lu, e, trans=1)
    return float(x[n]), x[:n], y[:n]


class FoldCurve:
    """The branch problem (:class:`dynamics.continuation.BranchProblem`) of a fold curve
    in the parameters (p, q) of ``problem_at(p, q)`` (an
    :class:`~dynamics.periodic.OrbitProblem`), followed in q: its state u = (z, p), or
    u = (p,) on the zero state (``zero_state``, the threshold curve).

    Parameters
    ----------
    problem_at
        (p, q) → the shooting problem.
    scales
        (s_z, s_p, s_q): the sizes of the state, of p and of q that the arclength weighs
        alike (the fold state's size, the spans asked for).
    size
        The number of unknowns of the shooting problem (its state's length).
    zero_state
        Follow g(0; p, q) = 0 (the threshold) instead of a fold of an orbit.
    tol
        The corrector stops when its scaled step is below ``tol`` times the point's size.
    """

    def __init__(self, problem_at, scales, size: int, zero_state: bool = False,
                 tol: float = 1e-9, max_iterations: int = 10):
        self.problem_at, self.size, self.zero_state = problem_at, size, zero_state
        self.sz, self.sp, self.sq = (max(float(s), 1e-300) for s in scales)
        self.tol, self.max_iterations = tol, max_iterations
        self.borders = None          # (b, c), from the first point on

    def scales(self, u, q):
        """The state's scales are inside :meth:`inner`: (1, s_q)."""
        return 1.0, self.sq

    def inner(self, a, b) -> float:
        """⟨a, b⟩ of u = (z, p), weighted by 1/s_z² and 1/s_p²."""
        a, b = np.asarray(a, float), np.asarray(b, float)
        return float(a[:-1] @ b[:-1] / self.sz ** 2 + a[-1] * b[-1] / self.sp ** 2)

    def stability(self, u, q):
        """Not computed along a fold curve."""
        return None, None

    def _split(self, u):
        u = np.asarray(u, float)
        z = np.zeros(self.size) if self.zero_state else u[:-1]
        return z, float(u[-1])

    def _test(self, z, p, q):
        """(F, J, g, v, w) at (z, p, q); the borders from J's SVD at the first call."""
        res, jac, _ = shoot(self.problem_at(p, q), z, True)
        if self.borders is None:
            self.borders = null_borders(jac)
        g, v, w = bordered(jac, *self.borders)
        return res, jac, g, v, w

    def _derivative(self, z, p, q, res, jv0, w, along: str):
        """(F_x, g_x) for x = p or q by a forward difference: one flow of one direction
        (v) at the shifted parameter against ``jv0`` = (J v) of the same flow unshifted."""
        scale = self.sp if along == "p" else self.sq
        h = 1e-6 * max(abs(p if along == "p" else q), scale)
        at = (p + h, q) if along == "p" else (p, q + h)
        r1, jv1, _ = shoot(self.problem_at(*at), z, jv0[1])
        return (r1 - res) / h, -float(w @ (jv1 - jv0[0])[:, 0]) / h

    def _jacobian(self, z, p, q, res, jac, v, w):
        """The rows [F; g] of the augmented Jacobian in the unknowns (z, p, q) (no z
        columns on the zero state)."""
        jv0 = (shoot(self.problem_at(p, q), z, v[:, None])[1], v[:, None])
        f_p, g_p = self._derivative(z, p, q, res, jv0, w, "p")
        f_q, g_q = self._derivative(z, p, q, res, jv0, w, "q")
        if self.zero_state:
            return np.array([[g_p, g_q]])
        h = 1e-6 * self.sz / np.linalg.norm(v)
        _, jac_v, _ = shoot(self.problem_at(p, q), z + h * v, True)
        g_z = -(w @ (jac_v - jac)) / h
        return np.block([[jac, f_p[:, None], f_q[:, None]],
                         [g_z[None, :], np.array([[g_p, g_q]])]])

    def correct(self, u, q, du, dq, scales):
        """Newton on [F; g; hyperplane] from the predicted (u, q), the hyperplane
        ⟨du, u′ − u⟩ + dq (q′ − q)/s_q = 0 (:meth:`inner`'s weights): the full augmented
        Jacobian at the first iteration, chord iterations after it (refreshed where they
        contract by less than 4 a step)."""
        z, p = self._split(u)
        u0, q0 = np.asarray(u, float).copy(), float(q)
        weights = np.r_[np.full(len(u0) - 1, 1 / self.sz ** 2), 1 / self.sp ** 2]
        plane = np.r_[np.asarray(du, float) * weights, dq / scales[1]]
        lu, last = None, np.inf
        for it in range(1, self.max_iterations + 1):
            res, jac, g, v, w = self._test(z, p, q)
            if lu is None:
                rows = self._jacobian(z, p, q, res, jac, v, w)
                lu = lu_factor(np.vstack([rows, plane[None, :]]))
            uz = np.r_[z, p] if not self.zero_state else np.r_[p]
            eqs = np.r_[res if not self.zero_state else [], g,
                        plane @ np.r_[uz - u0, q - q0]]
            step = -lu_solve(lu, eqs)
            if not np.all(np.isfinite(step)):
                raise NotConverged("the fold corrector diverged")
            if not self.zero_state:
                z = z + step[:-2]
            p, q = p + step[-2], q + step[-1]
            size = np.hypot(np.sqrt(self.inner(np.r_[z, p], np.r_[z, p])), q / self.sq)
            norm = np.hypot(np.sqrt(self.inner(step[:-1], step[:-1])), step[-1] / self.sq)
            if norm <= self.tol * max(size, 1e-300):
                self.borders = (w / np.linalg.norm(w), v / np.linalg.norm(v))
                return (np.r_[p] if self.zero_state else np.r_[z, p]), q, it
            if norm > 0.25 * last:          # the chord contracts too slowly: refresh
                lu = None
            last = norm
        raise NotConverged(f"the fold corrector did not converge in {self.max_iterations} "
                           "iterations")

    def start(self, u, q) -> np.ndarray:
        """The fold (or threshold) at the fixed q from ``u`` = (z, p) (or (p,))."""
        u = np.asarray(u, float)
        zero = np.zeros_like(u)
        out, _, _ = self.correct(u, q, zero, 1.0, (1.0, self.sq))
        return out
