"""Periodic orbits of pumped models by shooting, with the space-time symmetry of the ring.

The response of a parametrically pumped ring has the period T = 2·(2π/Γ). A chiral orbit
also obeys x(t + T/m) = S x(t), S the rotation by one region combined with w → −w
(m = 2N for a ring of N, :class:`OrbitProblem`): then one m-th of the period is enough,
and the orbit is a fixed point of the reduced map G(z) = S⁻¹ φ(z; t0, t0 + T/m). A state
z = (x, ẋ) of a model with M = I is flowed by DOP853 together with its variational
equations (Φ̇ = A(t) Φ with the model's exact tangent), so Newton on G(z) − z is exact.

Stability: the monodromy of the full period is (∂G/∂z)^m (S^m = I), so its Floquet
multipliers are μ^m for the eigenvalues μ of ∂G/∂z; the orbit is stable when all lie
inside the unit circle. A forced system has no trivial multiplier 1.

Why shooting and not harmonic balance: the model is small and dense (tens of modes), its
exact tangent is cheap, and DOP853's error control resolves the 1:3 internal resonance
without choosing harmonics; with the symmetry the flow spans T/6 (docs/steady.md).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from .bounds import NotConverged
from .protocol import SecondOrderModel, as_dense, identity_mass

MAX_EVALUATIONS = 200_000
"""Right-hand-side evaluations one flow may take (~16 700 DOP853 steps; a shot of the
modal model over T/6 takes ~220, its full-period sample ~1500): past it the flow is
stiff or blowing up, and it stops (:class:`NotConverged`) instead of running on."""

STAGNATION = (6, 0.5)
"""Newton on the orbit stops when its residual |G(z) − z| has not halved over the last
6 iterations: it sits in a local minimum of the residual with no orbit near the start."""

CHORD_RATE = 0.2
"""Newton on the orbit keeps its Jacobian while a full step shrinks the residual relative
to the state at least this much (5×); a slower step takes the Jacobian afresh."""

STATE_RTOL = 0.1
"""The tolerance of a shot without its variational equations, relative to the problem's:
without them in its error control DOP853 takes longer steps, and a weakly damped orbit
(multipliers near 1) amplifies the residual's error by 1/(1 − μ) into the orbit."""


@dataclass(frozen=True)
class OrbitProblem:
    """A periodic orbit to find: the model (M = I), the period T, and optionally the
    symmetry (S on positions, order m) that the orbit satisfies."""

    model: SecondOrderModel
    period: float
    symmetry: np.ndarray | None = None
    order: int = 1
    t0: float = 0.0
    rtol: float = 1e-9         # DOP853 is near its stability limit here: 1e-8 takes more steps

    def __post_init__(self):
        if not identity_mass(self.model):
            raise ValueError("shooting needs a model with identity mass")
        if (self.symmetry is None) != (self.order == 1):
            raise ValueError("give a symmetry with its order m > 1, or neither")

    @property
    def n(self) -> int:
        """Number of positions."""
        return self.model.mass.shape[0]

    @property
    def span(self) -> float:
        """The stretch one shot spans: T/m."""
        return self.period / self.order

    def state_symmetry(self) -> np.ndarray:
        """S acting on (x, ẋ)."""
        s = np.eye(self.n) if self.symmetry is None else self.symmetry
        return np.kron(np.eye(2), s)


def _seeds(jacobian, size: int):
    """The initial variational columns ``jacobian`` asks for: all (True), none (False or
    None), or the given directions (size, k)."""
    if jacobian is True:
        return np.eye(size)
    if jacobian is False or jacobian is None:
        return None
    return np.asarray(jacobian, float).reshape(size, -1)


def flow(model: SecondOrderModel, z0, t0: float, t1: float, rtol: float = 1e-9,
         jacobian=True, dense: bool = False, max_evaluations: int = MAX_EVALUATIONS):
    """(z(t1), ∂z(t1)/∂z0 or None, evaluations, solution) of ż = (ẋ, −Cẋ − f(x, t));
    :class:`NotConverged` past ``max_evaluations`` right-hand sides or where DOP853
    fails. ``jacobian`` may be an array (2n, k) of initial perturbations instead of
    True: then the second item is ∂z(t1)/∂z0 times them (k variational columns, not 2n:
    a directional derivative costs a fraction of the whole Jacobian)."""
    n = model.mass.shape[0]
    big = 2 * n
    seeds = _seeds(jacobian, big)
    jacobian = seeds is not None
    cols = seeds.shape[1] if jacobian else 0
    c = as_dense(model.damping)
    count = [0]

    def rhs(t, y):
        count[0] += 1
        if count[0] > max_evaluations:
            raise NotConverged(f"the flow over t = {t0:.6g} … {t1:.6g} took more than "
                               f"{max_evaluations} evaluations (stopped at t = {t:.6g}): "
                               "stiff or blowing up")
        x, v = y[:n], y[n:big]
        out = np.empty_like(y)
        out[:n] = v
        out[n:big] = -(c @ v) - model.force(x, t)
        if jacobian:
            p = y[big:].reshape(big, cols)
            k = as_dense(model.tangent(x, t))
            out[big:big + n * cols] = p[n:].ravel()
            out[big + n * cols:] = (-(k @ p[:n]) - c @ p[n:]).ravel()
        return out
    scale = max(np.abs(z0).max(), 1e-300)
    y0 = np.concatenate([z0, seeds.ravel()]) if jacobian else np.asarray(z0, float)
    atol = np.concatenate([np.full(big, 1e-3 * rtol * scale), np.full(big * cols, 1e-3 * rtol)]) \
        if jacobian else 1e-3 * rtol * scale
    sol = solve_ivp(rhs, (t0, t1), y0, method="DOP853", rtol=rtol, atol=atol,
                    dense_output=dense)
    if not sol.success:
        raise NotConverged(f"the flow failed: {sol.message}")
    z1 = sol.y[:big, -1]
    phi = sol.y[big:, -1].reshape(big, cols) if jacobian else None
    return z1, phi, int(sol.nfev), sol


def monodromy(model: SecondOrderModel, t0: float, t1: float, rtol: float = 1e-11) -> np.ndarray:
    """Φ = ∂z(t1)/∂z(t0) of ``model`` linearised about its zero state (ż = A(t) z with the
    tangent at x = 0): over one pump period, the Floquet matrix of the pumped linear model.
    The one variational flow of the project: the trimer's, the modal model's and the full
    plate's Floquet analyses all call it (the last on its linearisation about an orbit)."""
    n = model.mass.shape[0]
    _, phi, _, _ = flow(model, np.zeros(2 * n), t0, t1, rtol)
    return phi


def shoot(problem: OrbitProblem, z, jacobian=True, rtol: float | None = None):
    """(G(z) − z, ∂G/∂z − I or None, evaluations) for the reduced map
    G = S⁻¹ φ(·; t0, t0 + T/m). ``jacobian`` an array (2n, k) of directions D: the second
    item is (∂G/∂z − I) D. ``rtol`` the flow's, the problem's unless given."""
    s_inv = np.linalg.inv(problem.state_symmetry())
    z1, phi, nfev, _ = flow(problem.model, z, problem.t0, problem.t0 + problem.span,
                            problem.rtol if rtol is None else rtol, jacobian)
    res = s_inv @ z1 - z
    if phi is None:
        return res, None, nfev
    return res, s_inv @ phi - _seeds(jacobian, len(z)), nfev


def multipliers(problem: OrbitProblem, jac) -> np.ndarray:
    """Floquet multipliers of the full period from ∂G/∂z − I, by decreasing modulus."""
    mu = np.linalg.eigvals(jac + np.eye(len(jac))) ** problem.order
    return mu[np.argsort(-np.abs(mu))]


@dataclass
class PeriodicOrbit:
    """A converged orbit: its state at t0, the full-period multipliers and how it was found."""

    problem: OrbitProblem = field(repr=False)
    z0: np.ndarray
    multipliers: np.ndarray
    iterations: int
    residual: float
    evaluations: int

    @property
    def stable(self) -> bool:
        """All Floquet multipliers inside the unit circle."""
        return bool(np.abs(self.multipliers).max() < 1)

    def sample(self, t):
        """States (2n, len(t)) along the orbit at times ``t`` within one period of t0:
        one shot T/m is integrated and the rest follows from z(t + kT/m) = Sᵏ z(t)."""
        p = self.problem
        _, _, _, sol = flow(p.model, self.z0, p.t0, p.t0 + p.span, p.rtol * 1e-2,
                            jacobian=False, dense=True)
        t = np.asarray(t, float)
        flat = np.atleast_1d(t).ravel()
        k = np.clip(np.floor((flat - p.t0) / p.span), 0, p.order - 1).astype(int)
        z = sol.sol(flat - k * p.span)
        s, out = p.state_symmetry(), np.empty_like(z)
        power = np.eye(len(s))
        for shot in range(p.order):
            out[:, k == shot] = power @ z[:, k == shot]
            power = s @ power
        return out if t.ndim else out[:, 0]


def solve_orbit(problem: OrbitProblem, z_guess, tol: float = 1e-10, max_iterations: int = 25,
                verbose=None) -> PeriodicOrbit:
    """Newton on G(z) = z from ``z_guess`` (a transient's end, a lifted averaged fixed
    point, or the previous continuation point). Steps are halved while they do not lower
    the residual. The Jacobian (a variational flow, most of an iteration's cost) is
    reused while a step shrinks the residual by :data:`CHORD_RATE` or better (chord
    Newton), refreshed where it does not, and taken afresh at the converged orbit for its
    multipliers. ``verbose(iteration, relative residual, evaluations so far)`` after
    each iteration. :class:`NotConverged` after ``max_iterations``, or sooner where the
    residual stagnates (:data:`STAGNATION`)."""
    z = np.asarray(z_guess, float).copy()
    res, jac, nfev = shoot(problem, z)
    total, history = nfev, []
    for it in range(1, max_iterations + 1):
        dz = np.linalg.solve(jac, -res)
        lam, norm0 = 1.0, np.linalg.norm(res)
        while True:
            trial = z + lam * dz
            r_trial, _, nfev = shoot(problem, trial, False, STATE_RTOL * problem.rtol)
            total += nfev
            if np.linalg.norm(r_trial) < norm0 or lam < 1e-3:
                break
            lam *= 0.5
        size0 = max(np.linalg.norm(z), 1e-300)        # the step's start
        z, res = trial, r_trial
        size = max(np.linalg.norm(z), 1e-300)
        relative = float(np.linalg.norm(res) / size)
        history.append(float(np.linalg.norm(res)))    # absolute: a fall to z = 0 converges
        if verbose:
            verbose(it, relative, total)
        small = np.linalg.norm(res) <= 10 * tol * size
        # converged: the step was below tol, or the residual is so far below it that the
        # next step would be too
        if small and (np.linalg.norm(lam * dz) <= tol * size
                      or np.linalg.norm(res) <= 1e-2 * tol * size):
            _, jac, nfev = shoot(problem, z)
            return PeriodicOrbit(problem, z, multipliers(problem, jac), it, relative,
                                 total + nfev)
        span, factor = STAGNATION
        if len(history) > span and history[-1] > factor * history[-1 - span]:
            raise NotConverged(
                f"Newton on the periodic orbit stagnated at relative residual {relative:.1e} "
                f"(not halved over its last {span} of {it} iterations, {total} evaluations): "
                "no orbit near the start")
        if relative > CHORD_RATE * norm0 / size0 or lam < 1:
            # a slow step (relative to the state: a fall to the zero state shrinks both),
            # or one that needed halving: the Jacobian where z is now
            _, jac, nfev = shoot(problem, z)
            total += nfev
    raise NotConverged(f"the periodic orbit did not converge in {max_iterations} Newton "
                       f"iterations (relative residual {relative:.1e}, {total} evaluations)")


class OrbitBranch:
    """The branch problem (:class:`dynamics.continuation.BranchProblem`) of the orbits of
    ``problem_at(p)`` by shooting: states scaled by ``state_scale`` (the start's size),
    the parameter by ``parameter_scale`` (the span asked for), so the arclength weighs
    both alike whatever the state's size (a chiral branch that shrinks to the zero state
    reaches it). The corrector is Newton on G(z) − z = 0 and the hyperplane, chord
    iterations with the Jacobian of the last point (refreshed once if they stall); the
    exact Jacobian at each new point gives its Floquet multipliers and the next chord.
    """

    def __init__(self, problem_at, state_scale: float, parameter_scale: float,
                 tol: float = 1e-7, max_corrections: int = 6):
        self.problem_at, self.tol, self.max_corrections = problem_at, tol, max_corrections
        self.su, self.sp = max(state_scale, 1e-300), max(parameter_scale, 1e-300)
        # ∂G/∂z − I of the last few converged points, by (p, state): the chord of the next
        # corrector is the latest, and a point's multipliers need no second flow
        self._jacobians, self._jacobian = {}, None

    def scales(self, u, p):
        """The fixed scales of the state and the parameter."""
        return self.su, self.sp

    def inner(self, a, b) -> float:
        """Euclidean."""
        return float(a @ b)

    def _residual(self, u, p, jacobian=False):
        r, j, _ = shoot(self.problem_at(p), u, jacobian)
        return r, j

    def _converged_at(self, u, p) -> None:
        self._jacobian = self._residual(u, p, True)[1]
        self._jacobians[(float(p), u.tobytes())] = self._jacobian
        while len(self._jacobians) > 3:
            del self._jacobians[next(iter(self._jacobians))]

    def correct(self, u, p, du, dp, scales):
        """Chord Newton on (G(z) − z, hyperplane) from the predicted (u, p)."""
        su, sp = scales
        u0, p0 = np.array(u, float), float(p)
        u, jac, r_p, refreshed = u0.copy(), self._jacobian, None, False
        if jac is None:             # no converged point yet (a branch born at a threshold)
            jac = self._residual(u, p, True)[1]
        h = 1e-6 * max(abs(p0), self.sp)
        for it in range(1, 2 * self.max_corrections + 1):
            r, _ = self._residual(u, p)
            if r_p is None:
                r_p = (self._residual(u, p + h)[0] - r) / h
            a = np.block([[jac, r_p[:, None]], [du[None, :] / su, np.array([[dp / sp]])]])
            g = du @ (u - u0) / su + dp * (p - p0) / sp
            step = np.linalg.solve(a, -np.concatenate([r, [g]]))
            u, p = u + step[:-1], p + step[-1]
            if not np.all(np.isfinite(u)):
                raise NotConverged("the corrector diverged")
            if np.hypot(np.linalg.norm(step[:-1]) / self.su, step[-1] / self.sp) <= \
                    self.tol * max(np.hypot(np.linalg.norm(u) / self.su, p / self.sp), 1e-300):
                self._converged_at(u, p)
                return u, p, it
            if it == self.max_corrections and not refreshed:   # stalled: the exact one here
                jac, r_p, refreshed = self._residual(u, p, True)[1], None, True
        raise NotConverged(f"the corrector did not converge in {2 * self.max_corrections} "
                           "iterations")

    def start(self, u, p) -> np.ndarray:
        """The orbit at p from ``u`` (Newton at fixed p)."""
        z = solve_orbit(self.problem_at(p), u).z0
        self._converged_at(z, p)
        return z

    def stability(self, u, p):
        """(stable, Floquet multipliers) from the exact Jacobian at (u, p)."""
        u = np.asarray(u, float)
        jac = self._jacobians.get((float(p), u.tobytes()))
        if jac is None:
            self._converged_at(u, p)
            jac = self._jacobian
        mu = multipliers(self.problem_at(p), jac)
        return bool(np.abs(mu).max() < 1), mu
