"""Steady states, their continuation and the instability tongue, for the discrete trimer
and the modal plate model: the workflows behind ``chiral-plates steady``,
``continuation`` and ``tongue`` (docs/steady.md).

Both models go through one periodic-orbit layer (:mod:`dynamics.periodic`) and one
continuation layer (:mod:`dynamics.continuation`); this module only says, per model, how
to build the orbit problem at a parameter value, where to start, and how to read an
orbit out. The modal model starts from the averaged fixed point of the a-priori
discrete model (:func:`reduction.starts.apriori_chiral_start`), or, for the non-chiral
branch, from the end of a transient from mode 1.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from dynamics.continuation import ContinuationSettings, continue_branch
from dynamics.periodic import PeriodicOrbit, monodromy, multipliers, shoot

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
def transient_start(model, duration_us: float = 30.0, initial: str = "mode1"):
    """(start state, t0, end class) from a modal transient of ``model``'s pump."""
    from fem.modal import simulate_modal
    from fem.steady import start_from_run

    sim = model.sim
    cfg = sim.cfg.replace(duration_us=duration_us, initial=initial,
                          gamma_rad_per_us=model.gamma, delta_prime=model.delta_prime,
                          q_factor=sim.omega1 / model.rayleigh.mass_per_us)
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
        from reduction.starts import apriori_chiral_start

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


# --- the full plate: harmonic balance started from the modal orbit ---------------------------
def modal_orbit(model, branch: str = "chiral"):
    """The modal model's steady orbit on ``branch`` (chiral: from the a-priori averaged fixed
    point; non-chiral: from the end of a modal transient from mode 1)."""
    from dynamics.periodic import solve_orbit
    from reduction.starts import apriori_chiral_orbit

    if branch == "chiral":
        return apriori_chiral_orbit(model)
    start, t0, end = transient_start(model)
    if end["state"] != "non-chiral":
        raise ValueError(f"the modal transient from mode 1 ended {end['state']}: no "
                         "non-chiral state found to start from at these parameters")
    family = modal_family(model, "delta-prime", branch, start, t0)
    return solve_orbit(family.problem_at(family.p0), family.start)


def _singlet_coordinates(model, coefficients, harmonic_index: int, plate) -> np.ndarray:
    """|modal coordinate| (nm·µm, modes of unit ∫φ² dA) of one harmonic on each mode of
    ``model``'s basis: φᵀ M w / √(ρh)."""
    c = coefficients[:, 2 * harmonic_index: 2 * harmonic_index + 2]
    q = model.phi.T @ (plate.mass @ c) / np.sqrt(plate.material.areal_density)
    return np.hypot(q[:, 0], q[:, 1]) * 1e3


def fem_orbit_readout(orbit, model=None, modal=None) -> dict:
    """The full plate's orbit read as the modal ``steady`` reads its own (true maxima over
    the period, phase steps), plus the transients' read-out of the same motion (refined
    peaks of 0.01 µs samples), the amplitude of each kept harmonic at the centroids and,
    given the modal ``model`` and its ``modal`` orbit, the 3ω content beside the modal one."""
    from dynamics.readouts import periodic_maxima, phase_steps, steady_amplitudes
    from fem.units import NM_PER_UM

    p = orbit.problem
    plate, period = p.plate, p.basis.period
    t = np.linspace(0.0, period, 4096, endpoint=False)
    w = orbit.centroid_traces_nm(t)
    tr = np.arange(0.0, 30 * period, 0.01)
    wr = orbit.centroid_traces_nm(tr)
    out = {"amplitude_nm": periodic_maxima(w),
           "amplitude_nm_transient_readout": steady_amplitudes(tr, wr, fraction=1.0),
           "phase_steps_rad": phase_steps(t, w, p.basis.omega, 1.0),
           "harmonics": list(p.basis.harmonics),
           "harmonics_nm": {str(h): v for h, v in orbit.centroid_harmonics_nm().items()}}
    if model is not None and modal is not None and 3 in p.basis.harmonics:
        q = modal.sample(modal.problem.t0 + t)[: model.n]          # one flow of the modal orbit
        third = p.basis.harmonics.index(3)
        e = p.basis.values(modal.problem.t0 + t)[:, 2 * third: 2 * third + 2]
        cm, *_ = np.linalg.lstsq(e, ((model.probe @ q) * NM_PER_UM).T, rcond=None)
        # the modal orbit's 3ω on each mode: its own coordinates (Φ is M-orthonormal), on
        # modes of unit ∫φ² dA like the full plate's below
        cq, *_ = np.linalg.lstsq(e, q.T, rcond=None)
        modal_q = np.hypot(*cq) / np.sqrt(plate.material.areal_density) * 1e3
        fem_q = _singlet_coordinates(model, orbit.coefficients, third, plate)
        w_ratio = np.sqrt(np.diag(model.k0)) / (3 * p.basis.omega)     # Φ: eigenmodes of K0
        top = np.argsort(-fem_q)[:3]
        out["third_harmonic"] = {
            "fem_nm": out["harmonics_nm"]["3"], "modal_nm": np.hypot(*cm).tolist(),
            "modes": [{"mode": int(k), "omega_over_3omega": float(w_ratio[k]),
                       "fem_nm_um": float(fem_q[k]), "modal_nm_um": float(modal_q[k])}
                      for k in top]}
    return out


def fem_steady(mesh: str, delta_prime: float, branch: str = "chiral", harmonics=None,
               q_factor: float | None = None, gamma_rad_per_us: float | None = None,
               modes: int | None = None, progress=None) -> dict:
    """The full plate's steady state by harmonic balance (docs/steady_fem.md), as the
    ``steady --model fem`` JSON: started from the modal orbit (``modes`` modes,
    :data:`fem.modal.DEFAULT_MODES` by default) lifted to the mesh; Floquet multipliers of
    the plate linearised about it on the modal basis; the modal answer beside it."""
    from fem.harmonic_balance import HARMONICS, HarmonicBalance, solve_harmonic_balance
    from fem.modal import modal_model
    from fem.plate_floquet import floquet_multipliers
    from fem.steady import lifted_start, orbit_readout

    t_wall = time.perf_counter()
    model = modal_model(mesh, delta_prime, modes, q_factor, gamma_rad_per_us)
    modal = modal_orbit(model, branch)
    modal_read = orbit_readout(modal, model)
    problem = HarmonicBalance(model.sim.plate, HARMONICS if harmonics is None else harmonics)
    t_solve = time.perf_counter()
    orbit = solve_harmonic_balance(problem, lifted_start(problem, modal), progress=progress)
    solve_s = time.perf_counter() - t_solve
    mu = floquet_multipliers(orbit, model.phi)
    out = fem_orbit_readout(orbit, model, modal)
    out.update(floquet_multipliers_abs=[float(a) for a in np.abs(mu[:6])],
               stable=bool(np.abs(mu).max() < 1), floquet_basis_modes=model.n,
               period_us=problem.basis.period, iterations=orbit.iterations,
               krylov_iterations=orbit.krylov_iterations,
               preconditioners=orbit.preconditioners, residual=orbit.residual,
               unknowns=problem.size, samples_per_half_period=problem.basis.samples,
               modal_amplitude_nm=modal_read["amplitude_nm"],
               modal_stable=modal.stable, solve_s=solve_s,
               wall_s=time.perf_counter() - t_wall)
    out["_orbit"] = orbit
    return out


def write_orbit_run(prefix, orbit, readout: dict, periods: int = 10) -> list[str]:
    """The orbit as a run set at ``prefix``: ``periods`` periods of centroid traces at
    0.01 µs from t = 0, and the orbit's state at t = 0 as the end state (with ÿ), so that
    ``simulate --initial-run PREFIX`` continues it (same pump phase, time 0)."""
    from runfiles import EndState, RunPaths, RunRecord, write_run

    p = orbit.problem
    plate = p.plate
    t = np.arange(0.0, periods * p.basis.period, 0.01)
    w = orbit.centroid_traces_nm(t)
    y, v, a = orbit.state(0.0)
    key = plate.ops.trimesh.key
    meta = {"source": "steady --model fem (harmonic balance)",
            "results": {k: readout[k] for k in ("amplitude_nm", "phase_steps_rad", "harmonics",
                                                "harmonics_nm", "stable", "residual")},
            "gamma_rad_per_us": plate.modulation.gamma_rad_per_us,
            "delta_prime": plate.modulation.delta_prime}
    paths = RunPaths.from_prefix(prefix)
    write_run(paths, RunRecord(t, w, meta, EndState(0.0, y, v, a, plate.modulation.phase(0.0),
                                                    key)))
    return [str(f) for f in paths.outputs()]


def _modal_fundamental_nm(orbit, samples: int = 256) -> float:
    """|a_1 + i b_1| of centroid 0 of a modal orbit: its ω Fourier amplitude (nm)."""
    from fem.units import NM_PER_UM

    p, model = orbit.problem, orbit.problem.model
    t = p.t0 + np.arange(samples) * (p.period / samples)
    w = (model.probe[0] @ orbit.sample(t)[: model.n]) * NM_PER_UM
    return float(2 * np.abs(np.mean(w * np.exp(-2j * np.pi * np.arange(samples) / samples))))


def _nearest_on_curve(point, curve) -> tuple[float, int]:
    """(distance, index of the nearest vertex of the nearest segment) of (δ′, A) from the
    polyline ``curve``, in the plane of relative changes (see :func:`curve_distance`)."""
    p = np.asarray(point, float)
    c = np.asarray(curve, float) / p
    a, b = c[:-1], c[1:]
    d = b - a
    s = np.clip(np.einsum("ij,ij->i", 1.0 - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300),
                0.0, 1.0)
    dist = np.linalg.norm(a + s[:, None] * d - 1.0, axis=1)
    k = int(np.argmin(dist))
    return float(dist[k]), k + int(s[k] > 0.5)


def curve_distance(point, curve) -> float:
    """Distance of (δ′, A) from the polyline ``curve`` (rows of (δ′, A)) in the plane of
    relative changes (δ′ and A each divided by the point's own): at a fold, where A at a
    fixed δ′ is ill-conditioned, this still measures how far two branches lie apart."""
    return _nearest_on_curve(point, curve)[0]


def _arclength(points) -> np.ndarray:
    """Arclength along consecutive (δ′, A) points in the plane of relative changes."""
    c = np.asarray(points, float)
    return np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(c, axis=0) / c[1:], axis=1))]


def _folds(points) -> list[float]:
    """δ′ of the folds of a branch given as consecutive (δ′, A) points: where δ′ turns
    back, the vertex of the parabola δ′(s) through the three points around the turn
    (s: the relative-plane arclength)."""
    p, s = np.array([q[0] for q in points]), _arclength(points)
    out = []
    for k in range(1, len(p) - 1):
        if (p[k] - p[k - 1]) * (p[k + 1] - p[k]) < 0:
            c = np.polyfit(s[k - 1:k + 2] - s[k], p[k - 1:k + 2], 2)
            out.append(float(np.polyval(c, np.clip(-c[1] / (2 * c[0]), s[k - 1] - s[k],
                                                    s[k + 1] - s[k]))))
    return out


def _modal_reference(mesh, p_from, p_to, start, modes):
    """The modal chiral branch from ``p_from`` to ``p_to``: (model, curve, orbit_at,
    fundamentals), orbit_at(i) the modal orbit of row i, fundamentals its (δ′, nm) curve."""
    from fem.modal import modal_model

    model = modal_model(mesh, p_from if start is None else start, modes)
    family = modal_family(model, "delta-prime", "chiral")
    curve = continuation_between(family, p_from, p_to)

    def orbit_at(i):
        return PeriodicOrbit(family.problem_at(curve["rows"][i]["parameter"]),
                             curve["states"][i], np.array([]), 0, 0.0, 0)
    return model, curve, orbit_at, [(r["parameter"], _modal_fundamental_nm(orbit_at(i)))
                                    for i, r in enumerate(curve["rows"])]


def _corrected_modal_point(model, harmonics, orbit_at, modal_curve, i):
    """Modal point i lifted to the mesh and corrected normal to the modal branch there."""
    from fem.harmonic_balance import HarmonicBalance, solve_on_branch
    from fem.steady import lifted_start

    n, (p_m, a_i) = len(modal_curve), modal_curve[i]
    (pa, aa), (pb, ab) = modal_curve[max(i - 1, 0)], modal_curve[min(i + 1, n - 1)]
    t = np.array([(ab - aa) / a_i, (pb - pa) / p_m])
    t /= np.linalg.norm(t)
    problem = HarmonicBalance(model.sim.plate, harmonics, delta_prime=p_m)
    try:
        return solve_on_branch(problem, lifted_start(problem, orbit_at(i)), (t[0], t[1]))
    except RuntimeError as exc:
        raise RuntimeError(f"the full plate's branch could not start at the modal point "
                           f"δ′ = {p_m:.5f}: {exc}") from exc


def _branch_row(orbit, model, phi, modal_rows, modal_curve, wall_s, rejected=()) -> dict:
    """A full-plate branch point beside the nearest point of the modal branch; its Floquet
    multipliers on the basis ``phi``."""
    from fem.plate_floquet import floquet_multipliers

    p = orbit.problem.delta_prime
    mu = floquet_multipliers(orbit, phi)
    read = fem_orbit_readout(orbit)
    f = np.array(read["harmonics_nm"]["1"])
    a = float(f[0])
    dist, k = _nearest_on_curve((p, a), modal_curve)
    return {"parameter": p, "modal_parameter": modal_rows[k]["parameter"],
            # a chiral state has one fundamental at all three centroids: a branch that
            # has left the chiral one (at a branch point) shows here
            "centroid_fundamental_spread": float(np.ptp(f) / np.mean(f)),
            "amplitude_nm": read["amplitude_nm"][0],
            "modal_amplitude_nm": modal_rows[k]["amplitude"][0],
            "fundamental_nm": a, "modal_fundamental_nm": modal_curve[k][1],
            "curve_distance": dist, "stable": bool(np.abs(mu).max() < 1),
            "modal_stable": modal_rows[k]["stable"],
            "max_multiplier_abs": float(np.abs(mu).max()),
            "modal_max_multiplier_abs": modal_rows[k]["max_multiplier_abs"],
            "third_harmonic_nm": read["harmonics_nm"].get("3", [None])[0],
            "iterations": orbit.iterations, "residual": orbit.residual,
            "rejected_steps": len(rejected), "wall_s": wall_s}


# The Floquet basis of the full plate's branch points. Near the 1:3 loop's lower fold on
# `coarse` the 34-mode basis calls the unstable middle stable early (|μ| 0.96907 at
# δ′ = 0.17300, where 80 modes give 1.01446; docs/steady_fem.md); 80 modes cost 5.3 s a
# point against 1.8 s (coarse, δ′ = 0.2).
FLOQUET_MODES = 80


def fem_continuation(mesh: str, p_from: float, p_to: float, start: float | None = None,
                     points: int = 11, harmonics=None, modes: int | None = None,
                     progress=None, floquet_modes: int = FLOQUET_MODES) -> dict:
    """The full plate's chiral branch in δ′ by harmonic balance, continued on its own
    (:func:`fem.harmonic_continuation.continue_harmonic_balance`), beside the modal
    model's branch (pseudo-arclength continuation, ``modes`` modes).

    The modal branch gives the start and the step. Its first point and its point one step
    on are lifted to the mesh and corrected on the hyperplane normal to the modal branch
    (:func:`fem.harmonic_balance.solve_on_branch`); from there the full plate follows its
    own branch, with steps of at most the modal branch's length over ``points`` − 1 in the
    plane of relative (fundamental, δ′), shorter where the branch turns (the 1:3 loop).
    Each full-plate point gets its Floquet multipliers (on the lowest ``floquet_modes``
    modes, or the modal basis where that is larger), its distance
    from the modal curve (:func:`curve_distance`; branches compared by their fundamental,
    the ω amplitude at centroid 0) and the modal point nearest it. The folds of both
    branches are reported; so is a step the continuation could not take (``failed``).
    """
    from fem.harmonic_balance import HARMONICS
    from fem.harmonic_continuation import BranchStopped, continue_harmonic_balance
    from fem.modal import free_mode_basis

    t_wall = time.perf_counter()
    model, curve, orbit_at, modal_curve = _modal_reference(mesh, p_from, p_to, start, modes)
    phi = model.phi if floquet_modes <= model.n else free_mode_basis(model.sim, floquet_modes)
    arc = _arclength(modal_curve)
    step = arc[-1] / max(points - 1, 1)
    kept = HARMONICS if harmonics is None else harmonics
    rows, failed = [], []

    def record(orbit, t0, rejected=()):
        rows.append(_branch_row(orbit, model, phi, curve["rows"], modal_curve,
                                time.perf_counter() - t0, rejected))
        if progress:
            progress(rows[-1])

    ends = []
    for i in (0, min(int(np.searchsorted(arc, step - 1e-12)), len(arc) - 1)):
        t0 = time.perf_counter()
        ends.append(_corrected_modal_point(model, kept, orbit_at, modal_curve, i))
        record(ends[-1], t0)
    bounds = (min(p_from, p_to) * (1 - 1e-9), max(p_from, p_to) * (1 + 1e-9))
    if bounds[0] <= ends[-1].problem.delta_prime <= bounds[1]:
        t0 = time.perf_counter()
        try:
            for st in continue_harmonic_balance(*ends, step, bounds, max_points=20 * points):
                record(st.orbit, t0, st.rejected)
                t0 = time.perf_counter()
        except BranchStopped as stop:
            failed.append({"after_parameter": rows[-1]["parameter"], "failed": str(stop),
                           "wall_s": time.perf_counter() - t0})
            if progress:
                progress(failed[-1])
    return {"rows": rows, "failed": failed, "modal_rows": curve["rows"],
            "modal_curve": modal_curve, "folds": curve["folds"],
            "fem_folds": _folds([(r["parameter"], r["fundamental_nm"]) for r in rows]),
            "harmonics": list(kept), "modal_modes": model.n, "floquet_modes": phi.shape[1],
            "step": step,
            "wall_s": time.perf_counter() - t_wall}
