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
        """(F, J, g, data) at (z, p, q): g from the bordered system, data = (v, w); the
        borders from J's SVD at the first call."""
        res, jac, _ = shoot(self.problem_at(p, q), z, True)
        if self.borders is None:
            self.borders = null_borders(jac)
        g, v, w = bordered(jac, *self.borders)
        return res, jac, g, (v, w)

    def _accept(self, data) -> None:
        """After a converged point: the next borders are its null vectors."""
        v, w = data
        self.borders = (w / np.linalg.norm(w), v / np.linalg.norm(v))

    def _directions(self, data):
        """(D, weight): the real directions D whose J-derivative g needs (v), and the
        row vector that maps (J_x D) to g_x (−wᵀ)."""
        v, w = data
        return v[:, None], lambda jd: -float(w @ jd[:, 0])

    def _derivative(self, z, p, q, res, jd0, rule, along: str):
        """(F_x, g_x) for x = p or q by a forward difference: one flow of the directions
        D at the shifted parameter against ``jd0`` = (J D, D) of the same flow unshifted."""
        scale = self.sp if along == "p" else self.sq
        h = 1e-6 * max(abs(p if along == "p" else q), scale)
        at = (p + h, q) if along == "p" else (p, q + h)
        r1, jd1, _ = shoot(self.problem_at(*at), z, jd0[1])
        return (r1 - res) / h, rule((jd1 - jd0[0]) / h)

    def _gradient(self, z, p, q, jac, data) -> np.ndarray:
        """g_z = −wᵀ ∂_v J (second derivatives are symmetric): one full variational flow
        at z + h v."""
        v, w = data
        h = 1e-6 * self.sz / np.linalg.norm(v)
        _, jac_v, _ = shoot(self.problem_at(p, q), z + h * v, True)
        return -(w @ (jac_v - jac)) / h

    def _jacobian(self, z, p, q, res, jac, data):
        """The rows [F; g] of the augmented Jacobian in the unknowns (z, p, q) (no z
        columns on the zero state)."""
        seeds, rule = self._directions(data)
        jd0 = (shoot(self.problem_at(p, q), z, seeds)[1], seeds)
        f_p, g_p = self._derivative(z, p, q, res, jd0, rule, "p")
        f_q, g_q = self._derivative(z, p, q, res, jd0, rule, "q")
        if self.zero_state:
            return np.array([[g_p, g_q]])
        g_z = self._gradient(z, p, q, jac, data)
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
            res, jac, g, data = self._test(z, p, q)
            if lu is None:
                rows = self._jacobian(z, p, q, res, jac, data)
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
                self._accept(data)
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


class TorusCurve(FoldCurve):
    """The branch problem of a Neimark–Sacker (torus) curve: where a complex pair of the
    reduced map's multipliers μ, μ̄ crosses the unit circle, followed in q like a fold
    (:class:`FoldCurve`, u = (z, p)). The test is g = |μ| − 1 of the pair, tracked from
    point to point by nearness; with the pair's right and left eigenvectors r, l,
    dμ = lᴴ dJ r / lᴴ r, so g_z = Re(μ̄ lᴴ ∂_r J)/(|μ| lᴴ r), ∂_r J the derivative along
    r = r′ + i r″: two variational flows, at z + h r′ and z + h r″. A regular test
    function rather than a minimally augmented one (the pair is simple where it crosses;
    ``pair``: μ's estimate, default the complex pair nearest the unit circle at the
    start)."""

    def __init__(self, problem_at, scales, size: int, pair: complex | None = None,
                 tol: float = 1e-9, max_iterations: int = 10):
        super().__init__(problem_at, scales, size, False, tol, max_iterations)
        self.pair = pair        # None: the complex pair nearest the unit circle at the start

    def _test(self, z, p, q):
        from scipy.linalg import eig

        res, jac, _ = shoot(self.problem_at(p, q), z, True)
        mu, left, right = eig(jac + np.eye(len(jac)), left=True, right=True)
        upper = np.nonzero(np.imag(mu) > 1e-9)[0]
        if not len(upper):
            raise NotConverged("no complex pair of multipliers to follow")
        k = upper[np.argmin(np.abs(np.abs(mu[upper]) - 1) if self.pair is None
                            else np.abs(mu[upper] - self.pair))]
        l_r = np.conj(left[:, k]) @ right[:, k]
        return res, jac, float(abs(mu[k]) - 1), (mu[k], right[:, k], left[:, k], l_r)

    def _accept(self, data) -> None:
        self.pair = data[0]

    def _rate(self, data, jr) -> float:
        """d|μ| from (dJ) r (a complex vector)."""
        mu, _, left, l_r = data
        return float(np.real(np.conj(mu) * (np.conj(left) @ jr) / l_r) / abs(mu))

    def _directions(self, data):
        r = data[1]
        return np.column_stack([r.real, r.imag]), \
            lambda jd: self._rate(data, jd[:, 0] + 1j * jd[:, 1])

    def _gradient(self, z, p, q, jac, data) -> np.ndarray:
        mu, r, left, l_r = data
        h = 1e-6 * self.sz / np.linalg.norm(r)
        d = [(shoot(self.problem_at(p, q), z + h * part, True)[1] - jac) / h
             for part in (r.real, r.imag)]
        row = np.conj(left) @ (d[0] + 1j * d[1])
        return np.real(np.conj(mu) * row / l_r) / abs(mu)
