"""The parametric-instability tongue: where the zero state turns unstable over (detuning,
δ′), for the modal plate model (its linear Floquet multipliers against the a-priori
discrete boundary) and for the discrete trimer; the workflow behind ``chiral-plates
tongue`` (docs/steady.md)."""
from __future__ import annotations

import time

import numpy as np

from dynamics.periodic import monodromy

def _max_multiplier(model) -> float:
    """max |ρ| of the linear model over one pump period 2π/Γ (the zero state's Floquet)."""
    phi = monodromy(model, 0.0, 2 * np.pi / model.gamma, 1e-9)
    return float(np.abs(np.linalg.eigvals(phi)).max())


def zero_state_threshold(model, detuning: float = 1.0, delta_prime_max: float = 0.5,
                         par: dict | None = None) -> dict:
    """The zero state's parametric threshold δ′ at Γ/2ω1 = ``detuning`` (bisection of the
    linear model's max|ρ| = 1 over one pump period; None above ``delta_prime_max``) and
    the discrete model's boundary 2ω√(ε² + Δγ²)/δ_per (averaged theory, a-priori
    parameters of ``model``'s plate and Q)."""
    from scipy.optimize import brentq

    from reduction.parameters import discrete_parameters

    linear = model.with_pump()
    linear.nonlinear = False
    par = discrete_parameters(model.sim) if par is None else par
    w1 = model.sim.omega1
    g = lambda d: np.log(_max_multiplier(  # noqa: E731
        linear.with_pump(delta_prime=d, gamma_rad_per_us=2 * w1 * detuning)))
    threshold = brentq(g, 0.0, delta_prime_max, xtol=1e-6) if g(delta_prime_max) > 0 else None
    per = par["delta_per_delta_prime"] - par["neighbour_delta_per_delta_prime"]
    om, eps = par["omega"], par["epsilon"]
    return {"threshold_delta_prime": threshold, "epsilon": eps,
            "discrete_threshold_delta_prime": float(2 * om * np.hypot(eps, 2 * om * (detuning - 1))
                                                    / per)}


def tongue(mesh: str, detunings, delta_primes, modes: int | None = None, progress=None) -> dict:
    """The zero state's stability over (Γ/2ω1, δ′) for the modal model: the threshold δ′
    at each detuning (bisection of max|ρ| = 1, linear model), the discrete model's
    boundary δ = 2ω√(ε² + Δγ²) (a-priori parameters, averaged theory) beside it, and the
    chiral steady amplitude at each grid point inside the tongue."""
    from dynamics.periodic import solve_orbit
    from fem.modal import modal_model
    from fem.steady import orbit_problem, orbit_readout, rotation_in_modes
    from reduction.parameters import discrete_parameters
    from reduction.starts import apriori_chiral_start

    t_wall = time.perf_counter()
    base = modal_model(mesh, 0.1, modes)
    par = discrete_parameters(base.sim)
    w1 = base.sim.omega1
    symmetry = rotation_in_modes(base)
    rows = []
    for det in detunings:
        zero = zero_state_threshold(base, det, max(delta_primes), par)
        threshold, discrete = zero["threshold_delta_prime"], zero["discrete_threshold_delta_prime"]
        amps, stable, previous = {}, {}, None
        # down each column from its largest δ′, each point started from the one above it
        for d in sorted(delta_primes, reverse=True):
            amps[d] = stable[d] = None
            if threshold is None or d <= threshold * 1.02:
                continue
            model = base.with_pump(delta_prime=d, gamma_rad_per_us=2 * w1 * det)
            problem = orbit_problem(model, "chiral", symmetry)
            for start in ([previous] if previous is not None else []) + [None]:
                try:                     # the point above, else the a-priori fixed point
                    z = apriori_chiral_start(model, par) if start is None else start
                    orbit = solve_orbit(problem, z, max_iterations=12)
                except (RuntimeError, ValueError, np.linalg.LinAlgError):
                    continue
                # the stable chiral state is the one a transient reaches; an unstable one
                # is kept only where no stable one is found
                amps[d] = orbit_readout(orbit, model).amplitude_nm[0]
                stable[d] = orbit.stable
                if orbit.stable:
                    previous = orbit.z0
                    break
        rows.append({"detuning": float(det), "threshold_delta_prime": threshold,
                     "discrete_threshold_delta_prime": float(discrete),
                     "amplitude_nm": [amps[d] for d in delta_primes],
                     "stable": [stable[d] for d in delta_primes]})
        if progress:
            progress(det, threshold)
    return {"delta_prime": [float(d) for d in delta_primes], "rows": rows,
            "wall_s": time.perf_counter() - t_wall}


def trimer_tongue(params, detunings, deltas) -> dict:
    """The tongue of the discrete trimer: threshold δ at each γ/2ω from the Floquet
    multipliers of the full equations (bisection of max|ρ| = 1), the averaged closed form
    2ω√(ε² + Δγ²) beside it, and the chiral orbit's amplitude inside."""
    from scipy.optimize import brentq

    from dynamics.periodic import solve_orbit
    from reduced import steady as rs
    from reduced.floquet import floquet

    t_wall = time.perf_counter()
    rows = []
    for det in detunings:
        at = lambda d: params.with_(delta=float(d), gamma=2 * params.omega * det)  # noqa: E731
        hi = max(deltas)
        g = lambda d: floquet(at(d)).max_abs_multiplier - 1  # noqa: E731
        threshold = brentq(g, 0.0, hi, xtol=1e-9) if g(hi) > 0 else None
        closed = 2 * params.omega * np.hypot(params.epsilon, 2 * params.omega * (det - 1))
        amps, stable = [], []
        for d in deltas:
            amp = ok = None
            if threshold is not None and d > threshold * 1.02:
                try:
                    orbit = solve_orbit(rs.orbit_problem(at(d)), rs.averaged_guess(at(d)))
                    amp, ok = rs.orbit_readout(orbit, at(d)).amplitude[0], orbit.stable
                except (RuntimeError, ValueError, np.linalg.LinAlgError):
                    pass
            amps.append(amp)
            stable.append(ok)
        rows.append({"detuning": float(det), "threshold_delta_prime": threshold,
                     "discrete_threshold_delta_prime": float(closed), "amplitude_nm": amps,
                     "stable": stable})
    return {"delta_prime": [float(d) for d in deltas], "rows": rows,
            "wall_s": time.perf_counter() - t_wall}
