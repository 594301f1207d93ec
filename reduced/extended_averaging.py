"""The averaged (slow-flow) equations of the extended model (reduced/extended.py) with
the 1:3 term, its chiral fixed point and that point's stability.

With x_j = A_j e^{iωτ} + c.c. and z_s = B_s e^{3iωτ} + c.c. (amplitudes 2|A|, 2|B|),
φ_j = Δγ τ + β_j and C̃ = δ′C, first-order averaging of the module equations of
reduced/extended.py gives, beside eq:complexavgeoms for A_j,

    ω ΔȦ_j = ½ i [4g B A_j*² + (4/3) h |B|² A_j + ½ B Σ_i C̃_ij e^{−iφ_i}]       (per singlet)
    Ḃ = −½ ε_z B + i (Ω_z² − 9ω²)/(6ω) B
        + i/(6ω) [(4/3) g Σ_j A_j³ + (4/3) h Σ_j |A_j|² B + ½ Σ_j e^{iφ_j} (C̃A)_j].

The 1:3 terms are the resonant products: A*² B and A³ (the cubic energy), |B|²A and
|A|²B (the tuning), and the pump at 2ω taking A at ω to B at 3ω and back. With g = h =
C = 0 the B decouple and decay, and the A follow eq:complexavgeoms exactly.

On resonance (Δγ = 0) the chiral state A_j = a e^{−2πimj/N} of the pumped doublet
m = (N − 1)/2 (e^{−2πij/3} for the trimer), B_s = b_s is a fixed point: the phases of
every term agree for every j, so two complex equations (a, and b per singlet) hold for
all of them.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import minimize_scalar, root

from dynamics.bounds import NotConverged

from .averaging import complex_averaged_rhs, fixed_point_amplitude, fixed_point_phase
from .extended import ExtendedParams


def averaged_rhs(t, y, params: ExtendedParams) -> np.ndarray:
    """d/dτ of y = (A_0 … A_{N−1}, B_0 … B_{m−1}) (complex) by the module equations."""
    p = params.trimer
    n, w = p.n, p.omega
    a, b = np.asarray(y[:n], complex), np.asarray(y[n:], complex)
    da = complex_averaged_rhs(t, a, p)
    db = np.empty(len(b), complex)
    phase = np.exp(1j * (p.delta_gamma * t + p.betas))
    for k, (s, c) in enumerate(zip(params.singlets, params.pump_matrices())):
        da = da + 0.5j / w * (4 * s.forcing * b[k] * np.conj(a) ** 2
                              + (4 / 3) * s.tuning * abs(b[k]) ** 2 * a
                              + 0.5 * b[k] * (c.T @ np.conj(phase)))
        db[k] = (-0.5 * s.epsilon * b[k] + 1j * (s.omega_ratio ** 2 - 9 * w ** 2) / (6 * w) * b[k]
                 + 1j / (6 * w) * ((4 / 3) * s.forcing * np.sum(a ** 3)
                                   + (4 / 3) * s.tuning * np.sum(abs(a) ** 2) * b[k]
                                   + 0.5 * np.sum(phase * (c @ a))))
    return np.concatenate([da, db])


def _chiral(params: ExtendedParams, a, b) -> np.ndarray:
    """The chiral state of the pumped doublet m: A_j = a e^{−2πimj/N} (m = 1 for N = 3)."""
    p = params.trimer
    return np.concatenate([a * np.exp(-2j * np.pi * p.mode_number * np.arange(p.n) / p.n), b])


def chiral_fixed_point(params: ExtendedParams, guess=None) -> tuple[complex, np.ndarray]:
    """(a, b) of the chiral fixed point on resonance, from the trimer's (b = 0) unless
    ``guess`` = (a, b) is given. Raises RuntimeError where the solve does not converge."""
    p = params.trimer
    if p.delta_gamma != 0:
        raise ValueError("the chiral fixed point is stationary only on resonance (Δγ = 0)")
    m = len(params.singlets)
    if guess is None:
        r, c = fixed_point_amplitude(p), fixed_point_phase(p)
        if not np.isfinite(r):
            raise ValueError("below threshold: no chiral steady state")
        guess = (0.5 * r * np.exp(1j * c), np.zeros(m, complex))
    a0, b0 = guess

    def residual(u):
        a, b = u[0] + 1j * u[1], u[2::2] + 1j * u[3::2]
        f = averaged_rhs(0.0, _chiral(params, a, b), params)
        g = np.concatenate([[f[0]], f[p.n:]])       # oscillator 0 stands for all of them
        return np.ravel(np.column_stack([g.real, g.imag]))

    u0 = np.ravel(np.column_stack([np.r_[a0, b0].real, np.r_[a0, b0].imag]))
    sol = root(residual, u0, tol=1e-14)
    # hybr may stop at the round-off floor without calling it success: judge the residual
    if np.abs(residual(sol.x)).max() > 1e-12:
        raise NotConverged(f"no chiral fixed point found ({sol.message})")
    return complex(sol.x[0], sol.x[1]), sol.x[2::2] + 1j * sol.x[3::2]


def stability(params: ExtendedParams, a: complex, b) -> np.ndarray:
    """Eigenvalues of the full slow flow (every A_j and B_s, real and imaginary parts)
    linearised at the chiral fixed point: stable when every real part is negative (the
    pump fixes the phase, so no symmetry forces a zero eigenvalue)."""
    y0 = _chiral(params, a, np.asarray(b, complex))
    u0 = np.concatenate([y0.real, y0.imag])
    k = len(y0)

    def f(u):
        d = averaged_rhs(0.0, u[:k] + 1j * u[k:], params)
        return np.concatenate([d.real, d.imag])

    h = 1e-7 * max(1.0, np.abs(u0).max())
    jac = np.column_stack([(f(u0 + h * e) - f(u0 - h * e)) / (2 * h) for e in np.eye(2 * k)])
    return np.linalg.eigvals(jac)


def centroid_amplitude(params: ExtendedParams, a: complex, b) -> float:
    """Maximum over a period of the centroid x_j + Σ w_s z_s of the chiral fixed point
    (2|a| exactly with no singlet: the paper's r*)."""
    def centroid(theta):
        w = 2 * np.real(a * np.exp(1j * theta))
        for s, bs in zip(params.singlets, np.atleast_1d(b)):
            w = w + 2 * s.centroid_weight * np.real(bs * np.exp(3j * theta))
        return w

    theta = np.linspace(0.0, 2 * np.pi, 1024, endpoint=False)
    top = theta[np.argmax(centroid(theta))]
    step = theta[1]
    best = minimize_scalar(lambda th: -centroid(th), bounds=(top - step, top + step),
                           method="bounded", options={"xatol": 1e-12})
    return float(max(-best.fun, centroid(top)))


def predict_ratio_averaged(params: ExtendedParams, factor: float, steps: int = 10) -> dict:
    """R*(factor·δ′)/R*(δ′) of the averaged chiral fixed point, followed in ``steps``
    equal steps of the pump (δ and δ′ together) from the fitted one."""
    a, b = chiral_fixed_point(params)
    r0 = centroid_amplitude(params, a, b)
    for k in range(1, steps + 1):
        new = params.scaled(1 + (factor - 1) * k / steps)
        a, b = chiral_fixed_point(new, (a, b))
    stable = bool(np.all(stability(new, a, b).real < 0))
    r = centroid_amplitude(new, a, b)
    return {"ratio": r / r0, "amplitude_old": r0, "amplitude_new": r, "stable": stable}
