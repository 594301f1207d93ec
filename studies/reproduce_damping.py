"""The damping question of the reproduce report (docs/reproduce.md): why the paper's
windowed ε lies above its Rayleigh damping ω/Q. The bias of the windowed procedure on
exact discrete traces, the algorithmic damping of generalized-α, and (for the full plate)
a run with COMSOL-like integrator settings, fitted."""
from __future__ import annotations

import numpy as np

from .reproduce_runs import simulate_run, stage_store


def damping_question(q_factor: float = 100.0) -> dict:
    """Why the paper's windowed ε (0.01318) lies 26 % above its Rayleigh damping ω/Q.

    Two measurements: (1) the bias of the windowed procedure itself, on synthetic traces
    of the discrete model whose ε is exactly ω/Q (the fit's own error); (2) the damping
    that generalized-α adds at ω1, ε_num = 2·(−ln|λ|)/(ω0 Δt), for ρ∞ = 0.75 and 0.9
    and a range of steps per period (an adaptive step at rtol 1e-5 is not known here:
    the table says which step would be needed).
    """
    from dynamics.integrators import GeneralizedAlpha, algorithmic_damping
    from fitting import fit_traces
    from fitting.synthetic import synthetic_traces, true_alpha_in_r_star_units

    omega = 1.0492
    eps_rayleigh = omega / q_factor
    traces, truth = synthetic_traces(epsilon=eps_rayleigh, delta=0.085, omega=omega)
    fit = fit_traces(traces, global_fit=False)
    windowed = fit.windowed.epsilon
    bias = {"alpha": fit.windowed.alpha / true_alpha_in_r_star_units(truth, fit.R_star_nm) - 1,
            "delta": fit.windowed.delta / truth["delta"] - 1, "epsilon": windowed / eps_rayleigh - 1}
    rows = []
    for rho in (0.75, 0.9):
        for n in (5, 8, 10, 20, 50, 100):
            dt = 2 * np.pi / omega / n            # τ units: ω0 = 1, ω1 = ω
            rows.append({"rho_inf": rho, "steps_per_period": n,
                         "epsilon_num": 2 * algorithmic_damping(GeneralizedAlpha(rho), omega, dt)})
    return {"q_factor": q_factor, "epsilon_rayleigh": eps_rayleigh,
            "windowed_epsilon_on_exact_model": windowed,
            "windowed_bias_rel": bias["epsilon"], "windowed_bias": bias, "algorithmic": rows}


COMSOL_LIKE = {"rho_inf": 0.75, "steps_per_period": 8, "prewarp_modes": 0}
"""A generalized-α run as damped as COMSOL's could be: ρ∞ = 0.75 and a step of 8 per
period (a coarse adaptive step; COMSOL's own steps at rtol 1e-5 are not known here)."""


def damping_run_stage(s, root, progress) -> dict:
    """The full plate at δ′ = 0.1 with :data:`COMSOL_LIKE` settings, fitted: does strong
    algorithmic damping raise the fitted ε as it does the paper's?"""
    values = {**s.run_config(s.delta_prime_from, "mode1"), **COMSOL_LIKE}
    st = stage_store(root, "damping-run", {"config": values})
    done = st.load()
    if done is not None:
        return done
    from fitting import fit_traces, load_traces

    progress("full-plate run with COMSOL-like generalized-α settings")
    st.folder.mkdir(parents=True, exist_ok=True)
    run = simulate_run("fem", s.modes, values, str(st.folder / "run"))
    fit = fit_traces(load_traces(run["prefix"])).to_dict()
    return st.commit({"settings": COMSOL_LIKE, "mesh": s.mesh, "R_star_nm": fit["R_star_nm"],
                      "windowed_epsilon": fit["epsilon"],
                      "global_epsilon": fit["global"]["epsilon"]["value"],
                      "command": "chiral-plates simulate --mesh {} --delta-prime {} --rho-inf 0.75 "
                                 "--steps-per-period 8 --prewarp-modes 0; chiral-plates fit"
                      .format(s.mesh, s.delta_prime_from)})
