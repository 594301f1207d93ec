"""Chirality of steady states (app:chirality).

𝒞 = |⟨Σ_j e^{i(φ_j − φ_0)}⟩| with φ_j the phase of the complex amplitude A_j
(eq:complexcoordspos/vel); 𝒞 = 0 for phases spaced by exactly 2π/3. Phases are taken
relative to oscillator 0 so that a common drift (off resonance the state turns at γ/2
rather than ω) does not average a non-chiral state to zero; on resonance, in a steady
state, this is the paper's |⟨Σ_j e^{iφ_j}⟩|.
Δφ_max from cos Δφ_max = (2 − 𝒞²)/2 (:func:`dynamics.readouts.delta_phi_max`) bounds the
deviation from even spacing; :func:`dynamics.readouts.classify_end_state` reads the same
𝒞 from the positions alone (a lock-in at ω), for plate traces.
"""
from __future__ import annotations

import numpy as np

from .model import complex_amplitudes


def chirality_parameter(t, y, omega: float, n: int = 3) -> float:
    """𝒞 from a stretch of trajectory ``y`` (2N, m) at times ``t`` (m,)."""
    a = complex_amplitudes(t, y, omega, n)
    rel = np.exp(1j * (np.angle(a) - np.angle(a[0])))
    return float(np.abs(np.mean(np.sum(rel, axis=0))))


def phase_steps(t, y, omega: float, n: int = 3) -> np.ndarray:
    """Mean phase differences arg(A_{j+1}/A_j) (wrapping), rad; −2π/N for the ccw state."""
    a = complex_amplitudes(t, y, omega, n)
    return np.angle(np.mean(np.roll(a, -1, axis=0) * np.conj(a), axis=-1))
