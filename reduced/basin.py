"""Radius of the basin of attraction of the chiral steady amplitude (app:basin).

f_I(p) = 0 when every one of ``n_points`` random states on the 5-sphere of radius p
around y* (a point on the attracting loop, eq:xvattractorx/v at t = 0) ends, after
``t_end``, with all amplitudes (max of x_j over the last ``window`` time units) within
``tolerance`` of r*; else 1. p_basin comes from the paper's binary search (L = 5,
ε_p = 0.01). Random directions come from a seeded generator: reproducible.

Note: app:basin writes y* with phases c* + 2π(j−1)/3, which is a point of the
*clockwise* pattern; the attracting loop of eq:ansatz/eq:xvattractorx has
c* − 2π(j−1)/3, and that is the y* used here.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .averaging import fixed_point_amplitude, fixed_point_phase
from .ensemble import integrate_ensemble, steady_amplitudes, uniform_times
from .model import TrimerParams, chiral_state


@dataclass(frozen=True)
class BasinSettings:
    """Settings of the basin search of app:basin (the paper's values by default)."""

    n_points: int = 300
    t_end: float = 2000.0
    window: float = 40.0
    tolerance: float = 0.01
    upper: float = 5.0          # L
    precision: float = 0.01     # ε_p
    sample_dt: float = 0.02
    seed: int = 0
    rtol: float = 1e-6
    atol: float = 1e-9


def attractor_point(params: TrimerParams) -> np.ndarray:
    """y* = (x*, v*) on the chiral loop at t = 0."""
    return chiral_state(fixed_point_amplitude(params), fixed_point_phase(params), params)


def sphere_points(center: np.ndarray, radius: float, n: int, rng) -> np.ndarray:
    """``n`` points uniformly on the sphere of ``radius`` around ``center`` (normalised Gaussians)."""
    d = rng.standard_normal((n, center.size))
    return center + radius * d / np.linalg.norm(d, axis=1, keepdims=True)


def converged(params: TrimerParams, y0: np.ndarray, s: BasinSettings) -> np.ndarray:
    """For each initial state, whether all amplitudes end within ``tolerance`` of r*."""
    t_eval = uniform_times(s.t_end - s.window, s.t_end, s.sample_dt)
    res = integrate_ensemble(y0, params, (0.0, s.t_end), t_eval, rtol=s.rtol, atol=s.atol)
    amp = steady_amplitudes(res, s.window, params.n)
    ok = np.all(np.abs(amp - fixed_point_amplitude(params)) <= s.tolerance, axis=1)
    return ok & res.success


def indicator(params: TrimerParams, p: float, s: BasinSettings = BasinSettings(), rng=None) -> int:
    """f_I(p): 0 if all sampled points at distance p converge to r*, else 1."""
    rng = np.random.default_rng(s.seed) if rng is None else rng
    y0 = sphere_points(attractor_point(params), p, s.n_points, rng)
    return int(not np.all(converged(params, y0, s)))


@dataclass
class BasinResult:
    """p_basin and the (p, f_I(p)) evaluations of the search."""

    p_basin: float
    evaluations: list = field(default_factory=list)   # (p, f_I(p)) in search order


def basin_radius(params: TrimerParams, s: BasinSettings = BasinSettings(), progress=None
                 ) -> BasinResult:
    """p_basin by the binary search of app:basin.

    p_1 = L/2, p_{n+1} = p_n ± L/2^{n+1} (+ when f_I(p_n) = 0), for the smallest
    n_eval with L/2^{n_eval+1} ≤ ε_p; the result is p_{n_eval+1}.
    """
    if not np.isfinite(fixed_point_amplitude(params)):
        raise ValueError("no chiral fixed point at these parameters (below threshold)")
    n_eval = 1
    while s.upper / 2 ** (n_eval + 1) > s.precision:
        n_eval += 1
    rng = np.random.default_rng(s.seed)
    p = s.upper / 2
    out = BasinResult(float("nan"))
    for n in range(1, n_eval + 1):
        f = indicator(params, p, s, rng)
        out.evaluations.append((float(p), f))
        if progress:
            progress(n, n_eval, p, f)
        p = p + s.upper / 2 ** (n + 1) if f == 0 else p - s.upper / 2 ** (n + 1)
    out.p_basin = float(p)
    return out
