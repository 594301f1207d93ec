"""Steady states, their continuation and the instability tongue, for the discrete trimer
and the modal plate model: the workflows behind ``chiral-plates steady``,
``continuation`` and ``tongue`` (docs/steady.md).

Both models go through one periodic-orbit layer (:mod:`dynamics.periodic`) and one
continuation layer (:mod:`dynamics.continuation`); this module only says, per model, how
to build the orbit problem at a parameter value, where to start, and how to read an
orbit out. The modal model starts from the averaged fixed point of the a-priori
discrete model (:func:`fem.modal.discrete_parameters`), or, for the non-chiral branch,
from the end of a transient from mode 1.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from dynamics.continuation import ContinuationSettings, continue_branch
from dynamics.periodic import PeriodicOrbit, flow, multipliers, shoot

PARAMETER_NAMES = ("delta-prime", "detuning", "q-factor")


@dataclass
class Family:
    """A model family along one parameter: the orbit problem at p, its read-out, a start."""

    name: str
    problem_at: object          # p -> OrbitProblem
    readout: object             # orbit -> dict
    start: np.ndarray
    p0: float
    t0: float = 0.0


# --- the discrete trimer ----------------------------------------------------------------
def trimer_family(params, parameter: str, branch: str, guess=None) -> Family:
    """The trimer along ``parameter`` from ``params`` (chiral start: averaged fixed point)."""
    from reduced import steady as rs

    base = rs.orbit_problem(params, branch)

    def problem_at(p):
        q = rs.with_parameter(params, parameter, p)
        return rs.orbit_problem(q, branch)
    start = rs.averaged_guess(params) if guess is None else guess
    return Family("trimer", problem_at, lambda orbit: rs.orbit_readout(orbit, orbit.problem.model.params),
                  start, rs.parameter_value(params, parameter), base.t0)


# --- the modal plate model --------------------------------------------------------------
def modal_model(mesh: str, delta_prime: float, modes: int | None = None,
                q_factor: float | None = None, gamma_rad_per_us: float | None = None):
    """The modal model of ``mesh`` at δ′ (34 modes by default), pumped at 2ω1 unless given."""
    from fem.config import SimulationConfig
    from fem.modal import DEFAULT_MODES, ModalModel, modal_simulation

    values = {"mesh": mesh, "delta_prime": delta_prime, "prewarp_modes": 0,
              "frequency_correction": False}
    if q_factor is not None:
        values["q_factor"] = q_factor
    if gamma_rad_per_us is not None:
        values["gamma_rad_per_us"] = gamma_rad_per_us
    sim = modal_simulation(SimulationConfig.from_dict(values))
    return ModalModel(sim, modes or DEFAULT_MODES)


def apriori_chiral_start(model, par=None) -> np.ndarray:
    """The averaged fixed point (r*, c*) of the a-priori discrete trimer (own pump minus
    the neighbours' leak; ``par`` the a-priori parameters, computed if not given), as a
    ccw state of the modal model."""
    from fem.modal import discrete_parameters
    from fem.steady import chiral_start
    from reduced.averaging import fixed_point_amplitude, fixed_point_phase
    from reduced.model import TrimerParams

    par = discrete_parameters(model.sim) if par is None else par
    delta = model.delta_prime * (par["delta_per_delta_prime"] - par["neighbour_delta_per_delta_prime"])
    detuning = model.gamma / (2 * model.sim.omega1)
    tp = TrimerParams.from_omega(par["omega"], epsilon=model.c[0, 0] / par["omega0_rad_per_us"],
                                 delta=delta, alpha=par["alpha"])
    tp = tp.with_(gamma=2 * tp.omega * detuning)
    r, c = fixed_point_amplitude(tp), fixed_point_phase(tp)
    if not np.isfinite(r):
        raise ValueError(f"no chiral steady state at δ′ = {model.delta_prime}: below the "
                         "parametric threshold")
    return chiral_start(model, r, c)


def transient_start(model, duration_us: float = 30.0, initial: str = "mode1"):
    """(start state, t0, end class) from a modal transient of ``model``'s pump."""
    from fem.modal import simulate_modal
    from fem.steady import start_from_run

    sim = model.sim
    cfg = sim.cfg.replace(duration_us=duration_us, initial=initial,
                          gamma_rad_per_us=model.gamma, delta_prime=model.delta_prime,
                          q_factor=sim.omega1 / model.c[0, 0])
    run = simulate_modal(cfg, n_modes=model.n, progress=False)
    return start_from_run(model, run.final_state), run.final_state.t, run.summary["end_state"]


def modal_family(model, parameter: str, branch: str, start=None, t0: float = 0.0) -> Family:
    """The modal model along ``parameter`` (the rotation is computed once)."""
    from fem import steady as fs

    symmetry = fs.rotation_in_modes(model) if branch == "chiral" else None

    def problem_at(p):
        problem = fs.orbit_problem(fs.with_parameter(model, parameter, p), branch, symmetry)
        return problem if t0 == 0 else _shift(problem, t0)
    first = problem_at(fs.parameter_value(model, parameter))
    if start is None:
        start = apriori_chiral_start(first.model)
    return Family("modal", problem_at, lambda orbit: fs.orbit_readout(orbit, orbit.problem.model),
                  start, fs.parameter_value(model, parameter), t0)


def _shift(problem, t0):
    return replace(problem, t0=t0)


# --- one steady state, and a branch ----------------------------------------------------------
def steady(family: Family) -> dict:
    """The steady state at the family's own parameter value, as the ``steady`` JSON."""
    from dynamics.periodic import solve_orbit

    t_wall = time.perf_counter()
    orbit = solve_orbit(family.problem_at(family.p0), family.start)
    out = family.readout(orbit)
    out.update(floquet_multipliers_abs=[float(a) for a in np.abs(orbit.multipliers[:6])],
               stable=orbit.stable, period_us=orbit.problem.period,
               iterations=orbit.iterations, residual=orbit.residual,
               rhs_evaluations=orbit.evaluations, wall_s=time.perf_counter() - t_wall)
    return out


CONTINUATION = ContinuationSettings(ds=0.03, ds_max=0.04, tol=1e-7)
"""Branch points to 1e-7 of the state (their amplitudes to ~1e-7 nm): the chord
corrector needs half the iterations of 1e-9."""


def continuation_between(family: Family, p_from: float, p_to: float,
                         settings=CONTINUATION) -> dict:
    """The branch through the family's start, followed to both ``p_from`` and ``p_to``
    (one leg when the start is at an end), as one curve ordered from the ``p_from`` side."""
    bounds = (min(p_from, p_to), max(p_from, p_to))
    legs = [continuation(family, p, settings, bounds) for p in (p_from, p_to) if p != family.p0]
    if len(legs) == 1:
        return legs[0] if p_to != family.p0 else \
            {**legs[0], "rows": legs[0]["rows"][::-1], "states": legs[0]["states"][::-1]}
    down, up = legs
    return {"rows": down["rows"][::-1] + up["rows"][1:],
            "states": down["states"][::-1] + up["states"][1:], "folds": down["folds"] + up["folds"],
            "zero_state_at": down["zero_state_at"] or up["zero_state_at"],
            "bifurcations": down["bifurcations"] + up["bifurcations"],
            "stop_reason": f"{down['stop_reason']}; {up['stop_reason']}",
            "wall_s": down["wall_s"] + up["wall_s"]}


def continuation(family: Family, p_end: float, settings=CONTINUATION, bounds=None) -> dict:
    """The branch from the family's start towards ``p_end``, read out point by point."""
    t_wall = time.perf_counter()

    def residual(u, p, jacobian):
        r, j, _ = shoot(family.problem_at(p), u, jacobian)
        return r, j

    def stability(u, p, jac):
        mu = multipliers(family.problem_at(p), jac)
        return bool(np.abs(mu).max() < 1), mu

    zero = {}

    def through_zero(u, p, u_prev, p_prev):
        """The chiral branch meets the zero state (it then continues as −u, the same
        motion half a period later): stop, and place the branch point where p(a) =
        p* + c a², a the signed size of the state, passes a = 0."""
        a0, a1 = np.linalg.norm(u_prev), u @ u_prev / np.linalg.norm(u_prev)
        if a1 >= 0:
            return ""
        c = (p_prev - p) / (a0 ** 2 - a1 ** 2)
        zero["parameter"] = float(p_prev - c * a0 ** 2)
        return "the branch reached the zero state"

    branch = continue_branch(residual, family.start, family.p0, p_end, stability,
                             stop=through_zero, settings=settings, bounds=bounds)
    if zero:
        branch.points.pop()            # the point past zero is the same branch again
        span = abs(p_end - family.p0)  # that turn is the branch point, not a fold
        branch.folds = [f for f in branch.folds if abs(f - zero["parameter"]) > 1e-3 * span]
        branch.bifurcations = [b for b in branch.bifurcations  # its multipliers all tend to 1
                               if abs(b["parameter"] - zero["parameter"]) > 1e-3 * span]
    rows = []
    for pt in branch.points:
        orbit = PeriodicOrbit(family.problem_at(pt.parameter), pt.u, pt.spectrum, pt.iterations,
                              0.0, 0)
        read = family.readout(orbit)
        amp = read.get("amplitude_nm", read.get("amplitude"))
        rows.append({"parameter": pt.parameter, "amplitude": amp, "stable": pt.stable,
                     "max_multiplier_abs": float(np.abs(pt.spectrum).max())})
    return {"rows": rows, "states": [pt.u for pt in branch.points], "folds": branch.folds,
            "zero_state_at": zero.get("parameter"),
            "bifurcations": [
        {"parameter": b["parameter"], "crossing_abs": float(abs(b["crossing"])),
         "crossing_angle_rad": float(np.angle(b["crossing"]))} for b in branch.bifurcations],
        "stop_reason": branch.stop_reason, "wall_s": time.perf_counter() - t_wall}


# --- the parametric-instability tongue ------------------------------------------------------
def _max_multiplier(model) -> float:
    """max |ρ| of the linear model over one pump period 2π/Γ (the zero state's Floquet)."""
    z0 = np.zeros(2 * model.n)
    z0[0] = 1e-12
    _, phi, _, _ = flow(model, z0, 0.0, 2 * np.pi / model.gamma, 1e-9)
    return float(np.abs(np.linalg.eigvals(phi)).max())


def zero_state_threshold(model, detuning: float = 1.0, delta_prime_max: float = 0.5,
                         par: dict | None = None) -> dict:
    """The zero state's parametric threshold δ′ at Γ/2ω1 = ``detuning`` (bisection of the
    linear model's max|ρ| = 1 over one pump period; None above ``delta_prime_max``) and
    the discrete model's boundary 2ω√(ε² + Δγ²)/δ_per (averaged theory, a-priori
    parameters of ``model``'s plate and Q)."""
    from scipy.optimize import brentq

    from fem.modal import discrete_parameters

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
    from fem.modal import discrete_parameters
    from fem.steady import orbit_problem, orbit_readout, rotation_in_modes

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
                amps[d] = orbit_readout(orbit, model)["amplitude_nm"][0]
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
                    amp, ok = rs.orbit_readout(orbit, at(d))["amplitude"][0], orbit.stable
                except (RuntimeError, ValueError, np.linalg.LinAlgError):
                    pass
            amps.append(amp)
            stable.append(ok)
        rows.append({"detuning": float(det), "threshold_delta_prime": threshold,
                     "discrete_threshold_delta_prime": float(closed), "amplitude_nm": amps,
                     "stable": stable})
    return {"delta_prime": [float(d) for d in deltas], "rows": rows,
            "wall_s": time.perf_counter() - t_wall}


def paper_rule(model, delta_primes, r0_nm: float, delta_prime0: float) -> np.ndarray:
    """The paper's prediction R*(δ′) = R*₀ r*(δ′)/r*(δ′₀) (eq:newFEMfp) with the a-priori
    discrete parameters of ``model``: the curve the three-oscillator model draws."""
    from fem.modal import discrete_parameters
    from reduced.averaging import fixed_point_amplitude
    from reduced.model import TrimerParams

    par = discrete_parameters(model.sim)
    per = par["delta_per_delta_prime"] - par["neighbour_delta_per_delta_prime"]

    def r_star(d):
        return fixed_point_amplitude(TrimerParams.from_omega(
            par["omega"], epsilon=par["epsilon"], delta=per * d, alpha=par["alpha"]))
    return np.array([r0_nm * r_star(d) / r_star(delta_prime0) for d in delta_primes])
