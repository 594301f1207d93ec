"""Averaged amplitude equations and their closed-form consequences (Sec. nonlinear).

All formulas carry α (eq:fixedampalpha); α = 1 gives the paper's main-text forms.
"""
from __future__ import annotations

import numpy as np

from .model import TrimerParams


# --- equations --------------------------------------------------------------
def complex_averaged_rhs(t, a, params: TrimerParams):
    """eq:complexavgeoms for the N complex amplitudes A_j (array (N,) or (N, m)).

    ω Ȧ_j = ¼ i δ A_j* e^{i(Δγ t + β_j)} − ½ ω ε A_j + (3/2) i α |A_j|² A_j
            + ½ i k (2A_j − A_{j−1} − A_{j+1}) + ½ i (1 − ω²) A_j
    """
    a = np.asarray(a, complex)
    p = params
    w = p.omega
    beta = p.betas.reshape((p.n,) + (1,) * (a.ndim - 1))
    lap = 2 * a - np.roll(a, 1, axis=0) - np.roll(a, -1, axis=0)
    rhs = (0.25j * p.delta * np.conj(a) * np.exp(1j * (p.delta_gamma * t + beta))
           - 0.5 * w * p.epsilon * a + 1.5j * p.alpha * np.abs(a) ** 2 * a
           + 0.5j * p.k * lap + 0.5j * (1 - w ** 2) * a)
    return rhs / w


def reduced_rhs(t, a, params: TrimerParams):
    """eq:reducedeom: ω Ȧ = ¼ i δ A* e^{iΔγ t} − ½ ω ε A + (3/2) i α |A|² A (complex A)."""
    p = params
    w = p.omega
    return (0.25j * p.delta * np.conj(a) * np.exp(1j * p.delta_gamma * t)
            - 0.5 * w * p.epsilon * a + 1.5j * p.alpha * np.abs(a) ** 2 * a) / w


def real_reduced_rhs(t, rc, params: TrimerParams):
    """eq:realreducedeom (Δγ = 0) in (r, c) with A = (r/2) e^{ic}; α restored.

    ṙ = δ/(4ω) r sin 2c − ½ ε r,   ċ = δ/(4ω) cos 2c + 3α/(8ω) r².
    (With Δγ ≠ 0, c is measured in the frame rotating with Δγ/2 and ċ gains −Δγ/2.)
    """
    r, c = rc
    p = params
    w = p.omega
    dr = p.delta / (4 * w) * r * np.sin(2 * c) - 0.5 * p.epsilon * r
    dc = p.delta / (4 * w) * np.cos(2 * c) + 3 * p.alpha / (8 * w) * r ** 2 - 0.5 * p.delta_gamma
    return np.array([dr, dc])


def integrate_reduced(params: TrimerParams, a0: complex, t_eval, rtol=1e-9, atol=1e-12):
    """Integrate eq:reducedeom from A(0) = a0; returns A(t) at ``t_eval`` (complex)."""
    import cmath

    from scipy.integrate import solve_ivp

    t_eval = np.asarray(t_eval, float)
    # reduced_rhs (eq:reducedeom) on Python scalars: a fit integrates this ~10⁵ times,
    # and numpy's per-call cost on a two-number state dominates it (36 against 53 ms
    # for a 2000-unit trajectory)
    w, dg = float(params.omega), float(params.delta_gamma)
    pump, loss = 0.25j * float(params.delta) / w, 0.5 * float(params.epsilon)
    kerr = 1.5j * float(params.alpha) / w

    def f(t, y):
        re, im = float(y[0]), float(y[1])
        a = complex(re, im)
        d = pump * a.conjugate() * cmath.exp(1j * dg * t) - loss * a + kerr * (re * re + im * im) * a
        return [d.real, d.imag]

    sol = solve_ivp(f, (t_eval[0], t_eval[-1]), [a0.real, a0.imag], t_eval=t_eval,
                    rtol=rtol, atol=atol, method="DOP853")
    return sol.y[0] + 1j * sol.y[1]


# --- fixed points and time scales ------------------------------------------------
def _shift_root(params: TrimerParams) -> float:
    """√(δ² − (2ωε)²), NaN below threshold."""
    s = params.delta ** 2 - (2 * params.omega * params.epsilon) ** 2
    return float(np.sqrt(s)) if s >= 0 else float("nan")


def fixed_point_amplitude(params: TrimerParams) -> float:
    """r* of eq:fixedampalpha (eq:trimerfp on resonance): the stable steady amplitude.

    r*² = 4ωΔγ/(3α) + 2/(3α) √(δ² − (2ωε)²); NaN where no real root exists.
    """
    p = params
    r2 = 4 * p.omega * p.delta_gamma / (3 * p.alpha) + 2 / (3 * p.alpha) * _shift_root(p)
    return float(np.sqrt(r2)) if r2 >= 0 else float("nan")


def unstable_fixed_point_amplitude(params: TrimerParams) -> float:
    """r̃* of eq:unstablefixedampalpha (exists for Δγ > Δγ*)."""
    p = params
    r2 = 4 * p.omega * p.delta_gamma / (3 * p.alpha) - 2 / (3 * p.alpha) * _shift_root(p)
    return float(np.sqrt(r2)) if r2 >= 0 else float("nan")


def fixed_point_phase(params: TrimerParams) -> float:
    """c* (eq:trimerfp / eq:fixedampphase): sin 2c* = 2ωε/δ, on the stable branch (c* ∈ [π/4, π/2])."""
    p = params
    if p.delta == 0:
        return float("nan")
    s = 2 * p.omega * p.epsilon / p.delta
    return float(np.pi / 2 - 0.5 * np.arcsin(s)) if s <= 1 else float("nan")


def delta_gamma_star(params: TrimerParams) -> float:
    """Δγ* = √(δ² − (2ωε)²) / (2ω): half-width of the amplification window."""
    return _shift_root(params) / (2 * params.omega)


def gamma_min(params: TrimerParams) -> float:
    """γ_min = 2ω − Δγ* (eq:minshift): lowest modulation frequency with a stable steady state."""
    return 2 * params.omega - delta_gamma_star(params)


def gamma_window(params: TrimerParams) -> tuple[float, float]:
    """(γ−, γ+) = 2ω ∓ Δγ*: the bifurcation frequencies of app:consistency."""
    d = delta_gamma_star(params)
    return 2 * params.omega - d, 2 * params.omega + d


def growth_rate(params: TrimerParams) -> float:
    """g = ½ (δ/(2ω) − ε), the initial exponential growth constant (eq:mathieuab)."""
    return 0.5 * (params.delta / (2 * params.omega) - params.epsilon)


def nonlinear_time(params: TrimerParams, a0: float) -> float:
    """t_NL = ln(X_s / a0) / g with X_s = 1/√α (eq:nonlinearttgeneral)."""
    return float(np.log(1 / np.sqrt(params.alpha) / a0) / growth_rate(params))


def ringdown_frequency(params: TrimerParams) -> float:
    """Ω_rd = √((δ/(2ω))² − ε²) (eq:linearizationfreq); damping constant ε/2."""
    s = (params.delta / (2 * params.omega)) ** 2 - params.epsilon ** 2
    return float(np.sqrt(s)) if s >= 0 else float("nan")


def ringdown_damped_frequency(params: TrimerParams) -> float:
    """Ω_d = √(Ω_rd² − (ε/2)²): the frequency the ringdown actually oscillates at.

    Ω_rd is the natural frequency of eq:bphase, whose damping constant is ε/2
    (the fitting appendix inverts this: Ω_rd = √(Ω_d² + λ²))."""
    s = ringdown_frequency(params) ** 2 - 0.25 * params.epsilon ** 2
    return float(np.sqrt(s)) if s >= 0 else float("nan")


def fixed_point_summary(params: TrimerParams) -> dict:
    """Every closed-form number of the averaged theory, as a JSON-ready dict."""
    def clean(x):
        return None if not np.isfinite(x) else float(x)
    return {
        "r_star": clean(fixed_point_amplitude(params)),
        "c_star": clean(fixed_point_phase(params)),
        "r_tilde_star": clean(unstable_fixed_point_amplitude(params)),
        "gamma_min": clean(gamma_min(params)),
        "delta_gamma_star": clean(delta_gamma_star(params)),
        "growth_rate": clean(growth_rate(params)),
        "omega_rd": clean(ringdown_frequency(params)),
        "omega": params.omega,
        "gamma": params.gamma_value,
        "params": params.to_dict(),
    }
