"""Floquet analysis of the linearised trimer (Sec. linear, Fig. baselinespectra).

The monodromy matrix Φ(T), T = 2π/γ, of ẏ = J(t) y maps a state over one
modulation period; its eigenvalues are the Floquet multipliers ρ_i and a mode
grows where |ρ_i| > 1, at the rate ln|ρ|/T.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from dynamics import periodic

from .model import TrimerModel, TrimerParams


def monodromy(params: TrimerParams, rtol: float = 1e-11) -> np.ndarray:
    """Φ(T): the fundamental matrix of the linearised trimer over one period T = 2π/γ
    (:func:`dynamics.periodic.monodromy`; J(t) is :func:`~reduced.model.linear_matrix`)."""
    return periodic.monodromy(TrimerModel(params), 0.0, 2 * np.pi / params.gamma_value, rtol)


@dataclass(frozen=True)
class FloquetResult:
    """Floquet multipliers, modes and the period they belong to."""

    multipliers: np.ndarray   # ρ_i, sorted by decreasing |ρ|
    modes: np.ndarray         # columns: Floquet modes at t = 0 (complex)
    period: float

    @property
    def growth_rates(self) -> np.ndarray:
        """ln|ρ_i| / T."""
        return np.log(np.abs(self.multipliers)) / self.period

    @property
    def max_abs_multiplier(self) -> float:
        """|ρ| of the most amplified Floquet mode."""
        return float(np.abs(self.multipliers[0]))


def floquet(params: TrimerParams) -> FloquetResult:
    """Floquet multipliers and modes, sorted by decreasing |ρ|."""
    rho, vec = np.linalg.eig(monodromy(params))
    order = np.argsort(-np.abs(rho))
    return FloquetResult(rho[order], vec[:, order], 2 * np.pi / params.gamma_value)


def amplified_mode(params: TrimerParams, norm: float = 0.1) -> np.ndarray:
    """The amplified Floquet mode as a real initial state of Euclidean norm ``norm``.

    The eigenvector is rotated so its largest component is real, then its real
    part is taken (the paper's "amplified Floquet eigenstate, normalised to 0.1").
    """
    res = floquet(params)
    v = res.modes[:, 0]
    v = v * np.exp(-1j * np.angle(v[np.argmax(np.abs(v))]))
    y = v.real
    return norm * y / np.linalg.norm(y)
