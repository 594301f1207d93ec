"""Orbit families of the discrete trimer and the modal plate model along one parameter,
one steady state of a family, and its branch: the workflows behind ``chiral-plates
steady`` and ``continuation`` for those models (docs/steady.md).

Both models go through one periodic-orbit layer (:mod:`dynamics.periodic`) and one
continuation layer (:mod:`dynamics.continuation`); a :class:`Family` only says how to
build the orbit problem at a parameter value, where to start, and how to read an orbit
out. The modal model starts from the averaged fixed point of the a-priori discrete model
(:func:`reduction.starts.apriori_chiral_start`), or, for the non-chiral branch, from the
end of a transient from mode 1."""
from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from dynamics.continuation import ContinuationSettings, continue_branch
from dynamics.periodic import OrbitBranch, PeriodicOrbit

@dataclass
class Family:
    """A model family along one parameter: the orbit problem at p, its read-out, a start."""

    name: str
    problem_at: object          # p -> OrbitProblem
    readout: object             # orbit -> dynamics.orbits.OrbitReadout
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
    out = family.readout(orbit).to_dict()
    out.update(floquet_multipliers_abs=[float(a) for a in np.abs(orbit.multipliers[:6])],
               stable=orbit.stable, period_us=orbit.problem.period,
               iterations=orbit.iterations, residual=orbit.residual,
               rhs_evaluations=orbit.evaluations, wall_s=time.perf_counter() - t_wall)
    return out


CONTINUATION = ContinuationSettings(step=0.04)
"""Steps of at most 0.04 in the arclength of (state / its size at the start, parameter /
the span asked for); the points to 1e-7 of the state (:class:`dynamics.periodic.OrbitBranch`:
their amplitudes to ~1e-7 nm; the chord corrector needs half the iterations of 1e-9)."""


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


def follow_branches(curve_of, branches) -> dict:
    """``{branch: curve_of(branch)}``, each branch in a process of its own where there is
    more than one and more than one core (``curve_of`` picklable: a module-level function
    or a partial of one)."""
    import os
    from concurrent.futures import ProcessPoolExecutor

    if len(branches) > 1 and (os.cpu_count() or 1) > 1:
        with ProcessPoolExecutor(max_workers=len(branches)) as pool:
            jobs = {b: pool.submit(curve_of, b) for b in branches}
            return {b: job.result() for b, job in jobs.items()}
    return {b: curve_of(b) for b in branches}


def paper_rule_reference(family: Family, rows: list, start: float):
    """(δ′ grid, R* of the paper's rule, label) drawn from the modal chiral branch's own
    δ′ = 0.1 point (``rows`` of :func:`continuation`) with the a-priori parameters
    (:func:`reduction.starts.apriori_paper_rule`), or None where the rows do not reach
    δ′ = 0.1."""
    from reduction.starts import apriori_paper_rule

    ps = [r["parameter"] for r in rows]
    if not rows or not min(ps) <= 0.1 <= max(ps):
        return None
    low = [r for r in rows if r["stable"] and r["parameter"] <= 0.15]   # monotone there
    r0 = float(np.interp(0.1, [r["parameter"] for r in low], [r["amplitude"][0] for r in low]))
    xs = np.linspace(min(ps), max(ps), 200)
    return (xs, apriori_paper_rule(family.problem_at(start).model, xs, r0, 0.1),
            "the paper's rule from δ′ = 0.1 (a-priori parameters)")


def continuation(family: Family, p_end: float, settings=CONTINUATION, bounds=None) -> dict:
    """The branch from the family's start towards ``p_end``, read out point by point."""
    t_wall = time.perf_counter()
    lo, hi = bounds if bounds is not None else (min(family.p0, p_end), max(family.p0, p_end))
    orbits = OrbitBranch(family.problem_at, float(np.abs(family.start).max()), hi - lo)
    z0 = orbits.start(family.start, family.p0)
    # the second point a quarter step on at fixed p: the first secant
    p1 = family.p0 + np.sign(p_end - family.p0) * 0.25 * settings.step * (hi - lo)
    z1 = orbits.start(z0, p1)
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

    branch = continue_branch(orbits, (z0, family.p0), (z1, p1), (lo, hi), settings,
                             stop=through_zero)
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
        rows.append({"parameter": pt.parameter, "amplitude": list(family.readout(orbit).amplitude),
                     "stable": pt.stable,
                     "max_multiplier_abs": float(np.abs(pt.spectrum).max())})
    return {"rows": rows, "states": [pt.u for pt in branch.points], "folds": branch.folds,
            "zero_state_at": zero.get("parameter"),
            "bifurcations": [
        {"parameter": b["parameter"], "crossing_abs": float(abs(b["crossing"])),
         "crossing_angle_rad": float(np.angle(b["crossing"]))} for b in branch.bifurcations],
        "stop_reason": branch.stop_reason, "wall_s": time.perf_counter() - t_wall}
