"""Implicit time integrators for M ẍ + C ẋ + f(x, t) = 0."""
from .base import Integrator, NewtonStats, State, StepFailure, discrete_frequency, spectral_radius
from .generalized_alpha import GeneralizedAlpha
from .newmark import Newmark
from .prewarp import InertiaCorrection, LowRankUpdated, inertia_correction, prewarp_factors


def make_integrator(method: str = "generalized-alpha", rho_inf: float = 0.8,
                    beta: float = 0.25, gamma: float = 0.5) -> Integrator:
    if method == "generalized-alpha":
        return GeneralizedAlpha(rho_inf)
    if method == "newmark":
        return Newmark(beta, gamma)
    raise ValueError(f"unknown method '{method}' (newmark or generalized-alpha)")


__all__ = ["Integrator", "State", "StepFailure", "NewtonStats", "Newmark", "GeneralizedAlpha",
           "discrete_frequency", "spectral_radius", "make_integrator", "InertiaCorrection",
           "LowRankUpdated", "inertia_correction", "prewarp_factors"]
