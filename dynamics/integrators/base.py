"""The interface every time integrator shares (one solver per file, immutable objects).

An integrator steps a :class:`dynamics.SecondOrderModel` M ẍ + C ẋ + f(x, t) = 0: the
Newton matrix is built from the model's ``tangent`` (an approximation of ∂f/∂x),
factorised, and reused across iterations and steps until convergence slows. Newton
stops when the update, or the error it leaves (given the iteration's contraction), is
below ``tol`` relative to the state in the norm weighted by the model's ``norm_weights``.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from ..condensed import CondensedTangent
from ..lowrank import LowRankUpdated


class StepFailure(RuntimeError):
    """A step whose Newton iteration did not converge."""


@dataclass
class State:
    """Time, displacement, velocity and acceleration after a step (and its Newton count)."""

    t: float
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray | None      # None: not kept (the modal model's end state)
    iterations: int = 0
    contraction: float | None = None   # largest |Δx_k|/|Δx_k−1| seen from k = 3 on


@dataclass
class NewtonStats:
    """Newton iterations and factorisations over a run."""

    steps: int = 0
    iterations: int = 0
    max_iterations: int = 0
    factorizations: int = 0
    cut_steps: int = 0          # steps that had to be cut into parts to converge

    def record(self, its: int):
        """Count one step that took ``its`` iterations."""
        self.steps += 1
        self.iterations += its
        self.max_iterations = max(self.max_iterations, its)

    def to_dict(self) -> dict:
        """The counts and the mean iterations per step, for RUN.json."""
        return {"steps": self.steps, "iterations": self.iterations,
                "mean_iterations": self.iterations / max(self.steps, 1),
                "max_iterations": self.max_iterations, "factorizations": self.factorizations,
                "cut_steps": self.cut_steps}


class Integrator(ABC):
    """Implicit one-step method for M ẍ + C ẋ + f(x, t) = 0."""

    order: int = 2

    @abstractmethod
    def coefficients(self) -> tuple[float, float, float, float]:
        """(α_m, α_f, β, γ)."""

    @classmethod
    @abstractmethod
    def from_settings(cls, **settings) -> "Integrator":
        """The integrator from run settings (each method takes the keywords it has)."""

    def init(self, model, x0, v0, t0: float, solve_mass, a0=None) -> State:
        """Initial state with the consistent acceleration a0 = M⁻¹(−C v0 − f(x0, t0)),
        unless the caller knows a cleaner one (``a0``)."""
        x0, v0 = np.asarray(x0, float), np.asarray(v0, float)
        if a0 is None:
            a0 = solve_mass(-(model.damping @ v0) - model.force(x0, t0))
        return State(t0, x0.copy(), v0.copy(), np.asarray(a0, float))

    def step_matrix(self, model, x, t, dt, tangent=None):
        """c_a M + c_v C + (1 − α_f) K: the Newton matrix of one step, K the model's
        tangent at (x, t) unless given."""
        am, af, beta, gamma = self.coefficients()
        k = model.tangent(x, t) if tangent is None else tangent
        return ((1 - am) / (beta * dt * dt)) * model.mass + \
            ((1 - af) * gamma / (beta * dt)) * model.damping + (1 - af) * k

    def factorize(self, model, x, t, dt, factorized, tangent=None):
        """A solver of the step matrix: ``factorized(S).solve`` on the sparse S, with the
        low-rank inertia change of a prewarped model (``inertia_correction``) folded in.

        ``tangent`` (default: the model's at (x, t)) may be a matrix or a
        :class:`dynamics.condensed.CondensedTangent`, solved through its bordered system.
        """
        if isinstance(tangent, CondensedTangent):
            am, af, beta, gamma = self.coefficients()
            shift = ((1 - am) / (beta * dt * dt)) * model.mass + \
                ((1 - af) * gamma / (beta * dt)) * model.damping
            solve = tangent.solver(shift, 1 - af, factorized)
        else:
            solve = factorized(self.step_matrix(model, x, t, dt, tangent)).solve
        corr = model.inertia_correction
        if corr is None:
            return solve
        am, _, beta, _ = self.coefficients()
        return LowRankUpdated(solve, corr.basis, (1 - am) / (beta * dt * dt) * corr.c)

    def step(self, model, s: State, dt: float, factor, tol: float = 1e-8,
             max_iterations: int = 25, predictor=None, contraction: float | None = None) -> State:
        """One step from ``s``; ``factor`` solves with the (frozen) step matrix.

        Newton on x_{n+1} from ``predictor`` (default x_n); the equation is taken at
        t_{n+1−α_f} with the accelerations at n+1−α_m (Chung–Hulbert). It stops when an
        update is below ``tol`` of the state or, given the iteration's ``contraction``
        θ (a bound of |Δx_k+1|/|Δx_k|), when the error it leaves, θ/(1 − θ)·|Δx|, is.
        The state returned carries the contraction measured in this step (from the
        third update on: the second mostly measures the low modes, which the step
        matrix resolves far better than the mesh modes). Raises :class:`StepFailure`.
        """
        am, af, beta, gamma = self.coefficients()
        x_n, v_n, a_n = s.x, s.v, s.a
        base = x_n + dt * v_n + dt * dt * (0.5 - beta) * a_n
        # default x_{n+1} = x_n: with the trapezoidal rule the stiff mesh modes keep
        # velocities and accelerations of size ω_max x, ω_max² x, and a Taylor predictor
        # would inject them (amplified by (ω_maxΔt)²) into the nonlinear residual
        x = x_n.copy() if predictor is None else np.array(predictor, dtype=float)
        t_mid = s.t + (1 - af) * dt
        mass_damping, corr, wts = model.mass_damping, model.inertia_correction, model.norm_weights
        norm = lambda z: np.sqrt(wts @ (z * z))  # noqa: E731
        # relative to the state, or to its motion over a step where it passes through 0
        scale = max(norm(x_n), dt * norm(v_n), 1e-300)
        theta = 1.0 if contraction is None else min(float(contraction), 1.0)
        last, slow = None, None
        for it in range(1, max_iterations + 1):
            a = (x - base) / (beta * dt * dt)
            v = v_n + dt * ((1 - gamma) * a_n + gamma * a)
            r = model.force((1 - af) * x + af * x_n, t_mid)
            if mass_damping is None:
                r += (model.mass @ ((1 - am) * a + am * a_n)
                      + model.damping @ ((1 - af) * v + af * v_n))
            else:  # C = α M: one product with M
                r += model.mass @ ((1 - am) * a + am * a_n
                                   + mass_damping * ((1 - af) * v + af * v_n))
            if corr is not None:   # prewarped inertia M' = M − B diag(c) Bᵀ
                r += corr.apply((1 - am) * a + am * a_n)
            dx = -factor(r)
            x = x + dx
            if not np.all(np.isfinite(dx)):
                raise StepFailure(f"non-finite Newton update at t = {s.t:.6g}")
            size = norm(dx)
            if it >= 3 and last > 0:
                slow = max(slow or 0.0, size / last)
            last = size
            if size <= tol * scale or theta * size <= (1 - theta) * tol * scale:
                a = (x - base) / (beta * dt * dt)
                v = v_n + dt * ((1 - gamma) * a_n + gamma * a)
                return State(s.t + dt, x, v, a, it, slow)
        raise StepFailure(f"Newton did not converge in {max_iterations} iterations at "
                          f"t = {s.t:.6g} (last relative update {size / scale:.2e})")

    def describe(self) -> dict:
        """Name and coefficients, for RUN.json."""
        am, af, beta, gamma = self.coefficients()
        return {"method": type(self).__name__, "alpha_m": am, "alpha_f": af, "beta": beta,
                "gamma": gamma}


def amplification_matrix(integrator: Integrator, omega: float, dt: float) -> np.ndarray:
    """One-step map of (x, v, a) for the undamped oscillator ẍ + ω² x = 0."""
    am, af, beta, gamma = integrator.coefficients()
    k = omega ** 2
    amp = np.zeros((3, 3))
    for j, (x_n, v_n, a_n) in enumerate(np.eye(3)):
        base = x_n + dt * v_n + dt * dt * (0.5 - beta) * a_n
        # (1−α_m) a + α_m a_n + k ((1−α_f) x + α_f x_n) = 0 with a = (x − base)/(β dt²)
        c = (1 - am) / (beta * dt * dt)
        x = (c * base - am * a_n - k * af * x_n) / (c + k * (1 - af))
        a = (x - base) / (beta * dt * dt)
        amp[:, j] = [x, v_n + dt * ((1 - gamma) * a_n + gamma * a), a]
    return amp


def discrete_frequency(integrator: Integrator, omega: float, dt: float) -> float:
    """Frequency at which ``integrator`` rings an undamped oscillator ẍ + ω² x = 0.

    From the principal eigenvalues λ = |λ| e^{±iω̃Δt} of the amplification matrix.
    """
    lam = np.linalg.eigvals(amplification_matrix(integrator, omega, dt))
    return float(abs(np.angle(lam[np.argmax(np.abs(lam.imag))])) / dt)


def algorithmic_damping(integrator: Integrator, omega: float, dt: float) -> float:
    """Decay rate (1/time) that ``integrator`` adds to an undamped oscillator ẍ + ω² x = 0:
    −ln|λ|/Δt of the principal eigenvalues. A physical damping term ε ẋ decays the
    amplitude at ε/2, so the scheme adds ε_num = 2 × this rate (in units of 1/time)."""
    lam = np.linalg.eigvals(amplification_matrix(integrator, omega, dt))
    return float(-np.log(np.abs(lam[np.argmax(np.abs(lam.imag))])) / dt)


def spectral_radius(integrator: Integrator, omega_dt: float) -> float:
    """Largest |eigenvalue| of the amplification matrix at ωΔt."""
    return float(np.abs(np.linalg.eigvals(amplification_matrix(integrator, omega_dt, 1.0))).max())


def hermite(t0, t1, x0, v0, x1, v1, t):
    """Dense output between two step states: cubic Hermite interpolation of x(t) from
    (x, v) at both ends (fourth-order accurate), at the times ``t`` (columns)."""
    h = t1 - t0
    s = (np.asarray(t) - t0) / h
    h00, h10 = 2 * s ** 3 - 3 * s ** 2 + 1, s ** 3 - 2 * s ** 2 + s
    h01, h11 = -2 * s ** 3 + 3 * s ** 2, s ** 3 - s ** 2
    return (np.outer(x0, h00) + h * np.outer(v0, h10) + np.outer(x1, h01) + h * np.outer(v1, h11))
