"""The undamped, resonant reduced dynamics: conserved quantity, orbits and periods (app:conserved).

With ε = 0 and Δγ = 0, eq:realreducedeom conserves
C = (b r⁴ + 2a r² cos 2c)/(16 b) (eq:conserved), a = δ/(4ω), b = 3α/(8ω).
C < 0 on closed orbits around (r*, c*) = (√(2δ/3α), π/2), C > 0 on open orbits, and
C = 0 on the separatrix r = √(−(2a/b) cos 2c) (eq:nonzeroseparating).
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import quad
from scipy.special import ellipk

from .model import TrimerParams


def _ab(params: TrimerParams) -> tuple[float, float]:
    w = params.omega
    return params.delta / (4 * w), 3 * params.alpha / (8 * w)


def conserved_quantity(r, c, params: TrimerParams):
    """C(r, c) of eq:conserved."""
    a, b = _ab(params)
    return (b * np.asarray(r) ** 4 + 2 * a * np.asarray(r) ** 2 * np.cos(2 * np.asarray(c))) / (16 * b)


def level_curve(C: float, c, params: TrimerParams, branch: int = +1):
    """r(c) on the level C (eq:rfromC); ``branch`` ±1 is the inner sign. NaN where not real."""
    a, b = _ab(params)
    u = np.cos(2 * np.asarray(c, float))
    inner = (a / b) ** 2 * u ** 2 + 16 * C
    with np.errstate(invalid="ignore"):
        r2 = -(a / b) * u + branch * np.sqrt(inner)
        return np.where((inner >= 0) & (r2 >= 0), np.sqrt(np.maximum(r2, 0)), np.nan)


def separatrix(c, params: TrimerParams):
    """r = √(−(2a/b) cos 2c) (eq:nonzeroseparating), NaN outside π/4 < c < 3π/4."""
    a, b = _ab(params)
    v = -(2 * a / b) * np.cos(2 * np.asarray(c, float))
    return np.where(v >= 0, np.sqrt(np.maximum(v, 0)), np.nan)


def _b_constant(C: float, params: TrimerParams) -> float:
    a, b = _ab(params)
    return 4 * b / a * np.sqrt(abs(C))


def period_elliptic(C: float, params: TrimerParams) -> float:
    """Period of the orbit on level C by the complete elliptic integral K(m).

    Closed (C < 0): T = 2/(aB) K((B² − 1)/B²), B = (4b/a)√(−C) (eq:ellipticperiodclosed).
    Open (C > 0): T = 2/(a𝓑) K(−1/𝓑²), 𝓑 = (4b/a)√C (eq:ellipticperiodopen).
    """
    a, _ = _ab(params)
    B = _b_constant(C, params)
    if C < 0:
        return float(2 / (a * B) * ellipk((B ** 2 - 1) / B ** 2))
    if C > 0:
        return float(2 / (a * B) * ellipk(-1 / B ** 2))
    return float("inf")


def period_quadrature(C: float, params: TrimerParams) -> float:
    """The same period by direct quadrature (eq:periodclosed, eq:periodopen)."""
    a, _ = _ab(params)
    B = _b_constant(C, params)
    if C < 0:  # (2/a) ∫_B^1 du / √((u² − B²)(1 − u²)), both end singularities as weights
        val, _ = quad(lambda u: 1 / np.sqrt((u + B) * (1 + u)), B, 1, weight="alg",
                      wvar=(-0.5, -0.5))
        return float(2 / a * val)
    if C > 0:  # (2/a) ∫_0^1 du / √((u² + 𝓑²)(1 − u²))
        val, _ = quad(lambda u: 1 / np.sqrt((u * u + B * B) * (1 + u)), 0, 1, weight="alg",
                      wvar=(0.0, -0.5))
        return float(2 / a * val)
    return float("inf")


def linear_period(params: TrimerParams) -> float:
    """π/a: the small-orbit limit of the closed-orbit period (B → 1)."""
    return float(np.pi / _ab(params)[0])


def upper_envelope(t, x, n_grid: int | None = None):
    """Piecewise-linear interpolant of the local maxima of x(t) on a uniform grid."""
    from scipy.signal import find_peaks

    t, x = np.asarray(t), np.asarray(x)
    idx, _ = find_peaks(x)
    if len(idx) < 4:
        raise ValueError("too few oscillation maxima to form an envelope")
    grid = np.linspace(t[idx[0]], t[idx[-1]], n_grid or len(t))
    return grid, np.interp(grid, t[idx], x[idx])


def extracted_period(t, x, cutoff: float) -> float:
    """Amplitude-oscillation period of a trajectory, as in app:methods.

    Upper envelope, zero-phase Butterworth low-pass at angular frequency ``cutoff``,
    then the smallest spacing between adjacent local maxima of the filtered envelope
    (the smallest, because a missed maximum only makes a spacing longer).
    """
    from scipy.signal import butter, filtfilt, find_peaks

    grid, env = upper_envelope(t, x)
    dt = grid[1] - grid[0]
    nyquist = np.pi / dt
    bb, aa = butter(4, min(cutoff / nyquist, 0.99))
    smooth = filtfilt(bb, aa, env)
    # a true maximum of the amplitude oscillation stands out by a good part of its swing;
    # small wiggles (beats with the non-resonant modes) do not count
    idx, _ = find_peaks(smooth, prominence=0.25 * (smooth.max() - smooth.min() + 1e-300))
    if len(idx) < 2:
        return float("nan")
    return float(np.min(np.diff(grid[idx])))
