"""Modal prewarping: exact discrete frequencies for the lowest modes of a linear part.

An implicit scheme rings a mode of frequency ω at a discrete ω̃(ωΔt) < ω (the
trapezoidal rule: ω̃ = (2/Δt) arctan(ωΔt/2)). As in the prewarped bilinear transform,
give each of the lowest modes φ_k (M-orthonormal, K φ_k = ω_k² M φ_k) the inertia that
makes the scheme ring it at exactly ω_k: m'_k = (ω_k/ω'_k)² with ω̃(ω'_k) = ω_k, i.e.

    M' = M − B diag(c) Bᵀ,   B = M Φ,   c_k = 1 − (ω_k/ω'_k)²,

a rank-N change (c_k ≈ (ω_kΔt)²/6 for the trapezoidal rule). M' → M as Δt → 0, so the
scheme stays consistent and second order; the damping C keeps the physical M. Step
matrices S0 − a B diag(c) Bᵀ are solved with the Woodbury identity on the sparse S0.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..lowrank import LowRankUpdated
from .base import Integrator, discrete_frequency


@dataclass(frozen=True)
class InertiaCorrection:
    """M' − M = −B diag(c) Bᵀ (B = MΦ, dense, n × N)."""

    basis: np.ndarray      # B
    c: np.ndarray          # c_k

    def solver(self, solve_mass):
        """A solver of M' from one of M (Woodbury)."""
        return LowRankUpdated(solve_mass, self.basis, self.c)

    def apply(self, a: np.ndarray) -> np.ndarray:
        """(M' − M) a."""
        return -self.basis @ (self.c * (self.basis.T @ a))


def prewarp_factors(integrator: Integrator, omegas, dt: float) -> np.ndarray:
    """c_k such that ``integrator`` rings ω_k/√(1 − c_k) at exactly ω_k."""
    from scipy.optimize import brentq      # 0.3 s to import: only where a run prewarps

    out = []
    for w in np.asarray(omegas, float):
        target = lambda x: discrete_frequency(integrator, x, dt) - w  # noqa: E731
        hi = w * 1.01
        while target(hi) < 0:
            hi *= 1.05
            if hi * dt > 2.0:
                raise ValueError(f"cannot prewarp ω = {w:.4g}: ωΔt = {w * dt:.3g} is too large")
        out.append(1.0 - (w / brentq(target, w, hi, xtol=1e-14 * w, rtol=1e-14)) ** 2)
    return np.array(out)


def inertia_correction(mass, modes: np.ndarray, omegas, integrator: Integrator,
                       dt: float) -> InertiaCorrection:
    """The correction for the M-orthonormal ``modes`` (columns) of frequencies ``omegas``."""
    return InertiaCorrection(np.asarray(mass @ modes), prewarp_factors(integrator, omegas, dt))


class Prewarped:
    """``model`` as the integrator steps it: the same forces, the prewarped inertia.

    Implements :class:`dynamics.SecondOrderModel` explicitly (no attribute forwarding):
    M, C, the norm and the forces are the model's, ``inertia_correction`` is M' − M.
    """

    def __init__(self, model, correction: InertiaCorrection):
        self.model, self.inertia_correction = model, correction
        self.mass, self.damping = model.mass, model.damping
        self.mass_damping, self.norm_weights = model.mass_damping, model.norm_weights

    def force(self, x, t):
        """The model's f(x, t)."""
        return self.model.force(x, t)

    def tangent(self, x, t):
        """The model's ∂f/∂x."""
        return self.model.tangent(x, t)

