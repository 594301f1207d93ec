"""Small-k fixed points near π/3 phase spacing (app:perturb).

At k = 0 each oscillator is a lone nonlinear Mathieu oscillator (ω = 1) with the
fixed point (r, c) of eq:trimerfp; the ansatz eq:smallkansatz puts oscillators 2 and 3
at ±π/3 from oscillator 1, and first order in k gives r_j = r + k s_j, c_j = c + k d_j.

``perturbative_fixed_point`` solves that first-order problem from the averaged
equations eq:complexavgeoms themselves (implicit-function theorem: ∂F/∂u · u₁ = −∂F/∂k),
and ``fixed_point_by_newton`` follows the exact fixed point of the averaged equations,
the two being the analytic and numerical sides of Fig. piover3.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import fsolve

from dynamics.bounds import NotConverged

from .averaging import complex_averaged_rhs
from .model import TrimerParams

ANSATZ_OFFSETS = np.array([0.0, np.pi / 3, -np.pi / 3])


def decoupled_fixed_point(delta: float, epsilon: float) -> tuple[float, float]:
    """(r, c) of a single nonlinear Mathieu oscillator (eq:trimerfp with ω = 1, α = 1)."""
    s = 2 * epsilon / delta
    r = np.sqrt(2 / 3) * (delta ** 2 - 4 * epsilon ** 2) ** 0.25
    return float(r), float(np.pi / 2 - 0.5 * np.arcsin(s))


def _residual(u, k, delta, epsilon):
    """eq:complexavgeoms at rest for A_j = (r_j/2) e^{i(c_j + offset_j)}, γ = 2√(1+3k)."""
    r, c = u[:3], u[3:]
    a = 0.5 * r * np.exp(1j * (c + ANSATZ_OFFSETS))
    f = complex_averaged_rhs(0.0, a, TrimerParams(epsilon=epsilon, delta=delta, k=k))
    # scale out the amplitude so the residual is well conditioned in (r, c)
    g = f * np.exp(-1j * (c + ANSATZ_OFFSETS)) * 2
    return np.concatenate([g.real, g.imag / np.maximum(r, 1e-12)])


def perturbative_fixed_point(k: float, delta: float, epsilon: float):
    """First-order-in-k amplitudes r_j and phases φ_j = c_j + offset_j (rad)."""
    r0, c0 = decoupled_fixed_point(delta, epsilon)
    u0 = np.array([r0] * 3 + [c0] * 3)
    h = 1e-7
    jac = np.column_stack([(_residual(u0 + h * e, 0.0, delta, epsilon)
                            - _residual(u0 - h * e, 0.0, delta, epsilon)) / (2 * h)
                           for e in np.eye(6)])
    # k ≥ 0 only: a second-order one-sided difference
    dk = (-3 * _residual(u0, 0.0, delta, epsilon) + 4 * _residual(u0, h, delta, epsilon)
          - _residual(u0, 2 * h, delta, epsilon)) / (2 * h)
    u1 = np.linalg.solve(jac, -dk)
    u = u0 + k * u1
    return u[:3], u[3:] + ANSATZ_OFFSETS


def fixed_point_by_newton(k: float, delta: float, epsilon: float, start=None):
    """The exact fixed point of the averaged equations on the π/3 branch (r_j, φ_j)."""
    if start is None:
        r, phi = perturbative_fixed_point(k, delta, epsilon)
        start = np.concatenate([r, phi - ANSATZ_OFFSETS])
    u, info, ier, msg = fsolve(_residual, start, args=(k, delta, epsilon), full_output=True,
                               xtol=1e-13)
    if ier != 1:
        raise NotConverged(f"no fixed point on the π/3 branch at k = {k}: {msg}")
    return u[:3], u[3:] + ANSATZ_OFFSETS
