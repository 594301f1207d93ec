"""The orbit families the steady-state commands start from, one steady state as the
``steady`` JSON, branches in worker processes (docs/steady.md). Written against
:class:`dynamics.orbits.OrbitFamily`; a family's branch is
:func:`dynamics.orbit_branches.continuation_between`. The modal model's chiral family
starts from the averaged fixed point of the a-priori discrete model
(:func:`reduction.starts.modal_family`), its non-chiral family from the end of a
transient from mode 1 (:func:`transient_start`)."""
from __future__ import annotations

import time

import numpy as np

from dynamics.orbits import MARGINAL, NoStart


def transient_start(model, duration_us: float = 30.0, initial: str = "mode1"):
    """(start state, t0, end class) from a modal transient of ``model``'s pump."""
    from fem.modal import simulate_modal
    from fem.steady import start_from_run

    sim = model.sim
    cfg = sim.cfg.replace(duration_us=duration_us, initial=initial,
                          gamma_rad_per_us=model.gamma, detuning=None,
                          delta_prime=model.delta_prime,
                          q_factor=sim.omega1 / model.rayleigh.mass_per_us)
    run = simulate_modal(cfg, n_modes=model.n, progress=False)
    return start_from_run(model, run.final_state), run.final_state.t, run.summary["end_state"]


def modal_family_on(model, branch: str = "chiral", parameter: str = "delta-prime"):
    """The modal model's family on ``branch``: the chiral one from the a-priori start
    (:func:`reduction.starts.modal_family`), the non-chiral one from the end of a transient
    from mode 1 (ValueError where that transient does not end non-chiral)."""
    from fem.steady import ModalFamily
    from reduction.starts import modal_family

    if branch == "chiral":
        return modal_family(model, parameter)
    start, t0, end = transient_start(model)
    if end["state"] != "non-chiral":
        raise NoStart(f"the transient from mode 1 ended {end['state']}: no non-chiral state "
                         "found to start from at these parameters")
    return ModalFamily(model, start, parameter, branch, t0)


# --- one steady state, and a branch ----------------------------------------------------------
def steady(family, progress=None) -> dict:
    """The steady state of a shooting family (:class:`dynamics.orbits.ShootingFamily`) at
    its own parameter value, as the ``steady`` JSON; ``progress`` as in
    :meth:`dynamics.orbits.OrbitFamily.solve`."""
    t_wall = time.perf_counter()
    orbit = family.solve(progress=progress)
    stable, mu = family.stability(orbit)
    out = family.readout(orbit).to_dict()
    # |μ| within the monodromy's accuracy of 1 (an undamped model): marginal, no verdict
    marginal = len(mu) > 0 and abs(float(np.abs(mu).max()) - 1) <= MARGINAL
    out.update(floquet_multipliers_abs=[float(a) for a in np.abs(mu[:6])],
               stable=None if marginal else stable,
               stability="marginal" if marginal else ("stable" if stable else "unstable"),
               period_us=orbit.problem.period,
               iterations=orbit.iterations, residual=orbit.residual,
               rhs_evaluations=orbit.evaluations, wall_s=time.perf_counter() - t_wall)
    return out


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


def paper_rule_reference(family, rows: list, start: float):
    """(δ′ grid, R* of the paper's rule, label) drawn from the modal chiral branch's own
    δ′ = 0.1 point (``rows`` of :func:`dynamics.orbit_branches.continuation`) with the a-priori parameters
    (:func:`reduction.starts.apriori_paper_rule`), or None where the rows do not reach
    δ′ = 0.1."""
    from reduction.starts import apriori_paper_rule

    ps = [r["parameter"] for r in rows]
    if not rows or not min(ps) <= 0.1 <= max(ps):
        return None
    low = [r for r in rows if r["stable"] and r["parameter"] <= 0.15]   # monotone there
    r0 = float(np.interp(0.1, [r["parameter"] for r in low], [r["amplitude"][0] for r in low]))
    xs = np.linspace(min(ps), max(ps), 200)
    return (xs, apriori_paper_rule(family.with_parameter(start).model, xs, r0, 0.1),
            "the paper's rule from δ′ = 0.1 (a-priori parameters)")
