"""The paper's windowed fits (app:comsolfit, "Perform fits in different dynamic regions").

In dimensionless units (time τ = ω0 t, lengths in R*):

* ringdown: env/R* − 1 ≈ A e^{−λ(τ−τ_p)} cos(Ω_d (τ−τ_p)) (eq:decayingexp), A fixed to
  the overshoot at the peak τ_p; then ε = 2λ, Ω_rd = √(Ω_d² + λ²), α = 4ωΩ_rd/(3 r*²), r* = 1;
* growth: env/R* ≈ r0 e^{κτ}; then δ = 2ω(2κ + ε).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import curve_fit

from .traces import TraceError


@dataclass(frozen=True)
class WindowedFit:
    """The paper's windowed fit: α, δ, ε and the fitted λ, Ω_d, κ."""

    alpha: float
    delta: float
    epsilon: float
    omega: float
    lam: float
    omega_d: float
    kappa: float

    def to_dict(self) -> dict:
        """Every value, with Ω_rd."""
        return {"alpha": self.alpha, "delta": self.delta, "epsilon": self.epsilon,
                "omega": self.omega, "lambda": self.lam, "Omega_d": self.omega_d,
                "Omega_rd": float(np.hypot(self.omega_d, self.lam)), "kappa": self.kappa}


def ringdown_fit(tau: np.ndarray, y: np.ndarray, tau_peak: float) -> tuple[float, float]:
    """(λ, Ω_d) of A e^{−λ(τ−τ_p)} cos(Ω_d(τ−τ_p)) with A = y(τ_p)."""
    a = float(np.interp(tau_peak, tau, y))
    s = tau - tau_peak
    # starting guesses: Ω_d from the zero crossings, λ from the decay of the extrema
    crossings = s[np.flatnonzero(np.diff(np.sign(y)) != 0)]
    w_guess = np.pi / np.mean(np.diff(crossings)) if len(crossings) >= 2 else (
        np.pi / (2 * crossings[0]) if len(crossings) else 2 * np.pi / (s[-1] + 1e-12))
    lam_guess = max(np.log(abs(a) / (np.abs(y[len(y) // 2:]).max() + 1e-300)) / (s[-1] / 2), 1e-6)
    try:
        (lam, w), _ = curve_fit(lambda s_, lam_, w_: a * np.exp(-lam_ * s_) * np.cos(w_ * s_),
                                s, y, p0=[lam_guess, w_guess], maxfev=20000)
    except RuntimeError as exc:
        raise TraceError(f"ringdown fit failed: {exc}") from None
    return float(abs(lam)), float(abs(w))


def growth_fit(tau: np.ndarray, y: np.ndarray) -> float:
    """κ of r0 e^{κτ} (least squares on log y)."""
    if np.any(y <= 0):
        raise TraceError("growth window holds non-positive amplitudes")
    return float(np.polyfit(tau, np.log(y), 1)[0])


def windowed_fit(tau, env_rel, omega: float, growth, ringdown, tau_peak) -> WindowedFit:
    """All windows given in τ; ``env_rel`` = env / R*."""
    sel = (tau >= ringdown[0]) & (tau <= ringdown[1])
    lam, w_d = ringdown_fit(tau[sel], env_rel[sel] - 1.0, tau_peak)
    eps = 2 * lam
    alpha = 4 * omega * np.hypot(w_d, lam) / 3
    sel = (tau >= growth[0]) & (tau <= growth[1])
    kappa = growth_fit(tau[sel], env_rel[sel])
    delta = 2 * omega * (2 * kappa + eps)
    return WindowedFit(float(alpha), float(delta), float(eps), float(omega), lam, w_d, kappa)
