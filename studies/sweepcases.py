"""What one case of a sweep is, per ``kind`` of SPEC.toml: ``runner(case, folder) -> dict``.

Each runner calls the engine its standalone command calls, so a row equals that
command's JSON for the same inputs (tests/studies/test_sweep.py):

* ``trimer``: ``chiral-plates trimer trajectory`` (fields: the TrimerParams fields,
  ``t_end``, ``dt``, ``window``, ``initial``, ``initial_norm``, ``seed``);
* ``trimer-basin``: ``chiral-plates trimer basin`` (TrimerParams fields, ``points``,
  ``t_end``, ``seed``);
* ``simulate``: ``chiral-plates simulate`` (``model`` fem|modal, ``modes``, and any
  SimulationConfig field); the run files go to the case folder;
* ``steady``: ``chiral-plates steady`` of the modal model (``mesh``, ``delta_prime``,
  ``modes``, ``q_factor``, ``gamma_rad_per_us``, ``branch``) or the trimer (``model =
  "trimer"`` and TrimerParams fields);
* ``threshold``: the zero state's parametric threshold δ′ of the modal model at
  ``q_factor`` and ``detuning`` (linear Floquet, bisection), beside the discrete model's
  δ > 2ω√(ε² + Δγ²) with its a-priori parameters at that Q.

The plate kinds (``simulate``, ``steady`` of the modal model, ``threshold``) take
``device``: a device file (docs/devices.md, a path as the command line takes it), whose
fields the case's own override, as flags override ``--device``.
"""
from __future__ import annotations

import time

import numpy as np

from .sweepchecks import TRIMER_FIELDS, check_case, with_device


def _trimer_params(case: dict):
    from reduced.model import TrimerParams

    return TrimerParams(**{k: case[k] for k in TRIMER_FIELDS if k in case})


def trimer_case(case: dict, folder) -> dict:
    """One trajectory of the discrete trimer and its read-outs."""
    from reduced.trajectory import initial_state, trajectory

    check_case("trimer", case)
    p = _trimer_params(case)
    y0 = initial_state(p, case.get("initial", "floquet"), case.get("initial_norm", 0.1),
                       np.random.default_rng(case.get("seed", 0)))
    t0 = time.perf_counter()
    tr = trajectory(p, y0, t_end=case.get("t_end", 10000.0), dt=case.get("dt", 0.05),
                    window=case.get("window", 200.0))
    out = tr.summary()
    out.pop("params", None)
    out["wall_s"] = time.perf_counter() - t0
    return out


def trimer_basin_case(case: dict, folder) -> dict:
    """p_basin of app:basin for one parameter set."""
    from reduced.basin import BasinSettings, basin_radius

    check_case("trimer-basin", case)
    s = BasinSettings(n_points=case.get("points", 300), t_end=case.get("t_end", 2000.0),
                      seed=case.get("seed", 0))
    t0 = time.perf_counter()
    res = basin_radius(_trimer_params(case), s)
    return {"p_basin": res.p_basin, "evaluations": len(res.evaluations),
            "wall_s": time.perf_counter() - t0}


_PREPARED: dict = {}   # per worker process: the last Simulation of each mesh (modes, operators)


def simulate_case(case: dict, folder) -> dict:
    """A plate run (full or modal) into the case folder; the simulate JSON's read-outs."""
    from fem.config import SimulationConfig

    check_case("simulate", case)
    fields, plate = with_device(case)
    values = {k: v for k, v in {**fields, **plate}.items() if k not in ("model", "modes")}
    cfg = SimulationConfig.from_dict(values)
    prefix = str(folder / "run")
    from fem.runs import run_plate

    model, sim = case.get("model", "fem"), None
    if model == "modal":
        from fem.modal import modal_simulation
        sim = _PREPARED[cfg.mesh] = modal_simulation(cfg, _PREPARED.get(cfg.mesh))
    result = run_plate(cfg, prefix, model, fields.get("modes"), resume=None, progress=False,
                       sim=sim)
    meta = result.meta
    if meta["status"] != "completed":
        raise RuntimeError(f"run ended '{meta['status']}': {meta['message']}")
    r = meta["results"]
    return {"steady_amplitude_nm": r["steady_amplitude_nm"], "phase_steps_rad": r["phase_steps_rad"],
            "end_state": r["end_state"]["state"], "direction": r["end_state"]["direction"],
            "delta_phi_max_rad": r["end_state"]["delta_phi_max_rad"],
            "omega0_rad_per_us": meta["omega0_rad_per_us"],
            "omega1_rad_per_us": meta["omega1_rad_per_us"], "wall_s": meta["wall_s"]}


def steady_case(case: dict, folder) -> dict:
    """A periodic steady state (``steady`` JSON, lists flattened by the table)."""
    from fem.modal import modal_model

    from reduced.steady import TrimerFamily

    from .families import modal_family_on, steady

    check_case("steady", case)
    branch = case.get("branch", "chiral")
    if case.get("model", "modal") == "trimer":
        out = steady(TrimerFamily(_trimer_params(case), branch=branch))
    else:
        case, plate = with_device(case)
        model = modal_model(case.get("mesh", "paper"), case["delta_prime"], case.get("modes"),
                            case.get("q_factor"), case.get("gamma_rad_per_us"), plate)
        out = steady(modal_family_on(model, branch))
    return {k: v for k, v in out.items() if k not in ("rhs_evaluations",)}


def threshold_case(case: dict, folder) -> dict:
    """The modal model's parametric threshold δ′ at (Q, Γ/2ω1) and the discrete model's."""
    from fem.modal import modal_model

    from .tongues import zero_state_threshold

    check_case("threshold", case)
    t0 = time.perf_counter()
    case, plate = with_device(case)
    model = modal_model(case.get("mesh", "paper"), 0.1, case.get("modes"), case["q_factor"],
                        plate=plate)
    # the case's detuning, else its device's (with_device keeps it with the plate's fields)
    out = zero_state_threshold(model, plate.get("detuning", 1.0), case.get("delta_prime_max", 0.5))
    out["wall_s"] = time.perf_counter() - t0
    return out


RESULTS = {
    "trimer": ("chirality", "delta_phi_max", "end_state", "phase_steps_rad", "r_star",
               "steady_amplitude", "t_end", "wall_s"),
    "trimer-basin": ("evaluations", "p_basin", "wall_s"),
    "simulate": ("delta_phi_max_rad", "direction", "end_state", "omega0_rad_per_us",
                 "omega1_rad_per_us", "phase_steps_rad", "steady_amplitude_nm", "wall_s"),
    "steady": ("amplitude", "amplitude_nm", "floquet_multipliers_abs", "fundamental",
               "fundamental_nm", "iterations", "period_us", "phase_steps_rad", "residual",
               "stability", "stable", "third_harmonic", "third_harmonic_nm", "wall_s"),
    "threshold": ("discrete_threshold_delta_prime", "epsilon", "threshold_delta_prime",
                  "wall_s"),
}
"""The results each kind's runner returns (the table flattens a list or a table ``r``
into ``r_0``, ``r_1``, … or ``r_key``): what a ``[plot]`` may name besides the case's
own fields, checked before the sweep runs (tests/studies/test_sweep.py holds each
runner to it)."""

RUNNERS = {"trimer": trimer_case, "trimer-basin": trimer_basin_case, "simulate": simulate_case,
           "steady": steady_case, "threshold": threshold_case}
"""The case kinds of SPEC.toml."""
