"""Implicit time integrators for M ẍ + C ẋ + f(x, t) = 0 (one per file).

``INTEGRATORS`` is the one registry of method names: the run configuration checks
against it and the command line offers its keys. To add an integrator: a file with a
frozen dataclass implementing :class:`Integrator.coefficients` and ``from_settings``,
and a line here.
"""
from .base import (Integrator, NewtonStats, State, StepFailure, algorithmic_damping,
                   amplification_matrix,
                   discrete_frequency, hermite, spectral_radius)
from .generalized_alpha import DEFAULT_RHO_INF, GeneralizedAlpha
from .newmark import Newmark
from .prewarp import InertiaCorrection, Prewarped, inertia_correction, prewarp_factors

INTEGRATORS = {"generalized-alpha": GeneralizedAlpha, "newmark": Newmark}


def make_integrator(method: str = "generalized-alpha", rho_inf: float = DEFAULT_RHO_INF,
                    beta: float = 0.25, gamma: float = 0.5) -> Integrator:
    """The integrator named ``method`` (a key of ``INTEGRATORS``); each takes the settings
    it has (ρ∞ for generalized-α, β and γ for Newmark)."""
    if method not in INTEGRATORS:
        raise ValueError(f"unknown method '{method}' ({' or '.join(INTEGRATORS)})")
    return INTEGRATORS[method].from_settings(rho_inf=rho_inf, beta=beta, gamma=gamma)


__all__ = ["Integrator", "State", "StepFailure", "NewtonStats", "Newmark", "GeneralizedAlpha",
           "DEFAULT_RHO_INF", "INTEGRATORS", "algorithmic_damping", "amplification_matrix", "discrete_frequency", "hermite",
           "spectral_radius", "make_integrator", "InertiaCorrection", "Prewarped",
           "inertia_correction", "prewarp_factors"]
