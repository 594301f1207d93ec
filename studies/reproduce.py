"""The paper's continuum workflow end to end (sec:comsol, app:comsolfit): ``chiral-plates
reproduce``.

Stages, each a :class:`runfiles.keyed.KeyedResult` keyed by all of its inputs (a re-run
reads them back; a changed input recomputes what depends on it):

1. ``modes``: the eigen study (Fig. comsol(a, b));
2. ``run``: δ′ = 0.1 from mode 1 (the paper's start), δ′ = 0.2 from mode 1 and from the
   ccw chiral mode, 30 µs, traces at 0.01 µs (modal model or full plate; the full
   plate's runs go in parallel, one thread each);
3. ``fit``: the windowed procedure of app:comsolfit and the global fit, on δ′ = 0.1;
4. ``predict``: the δ′ = 0.2 chiral amplitude by the paper's rule (eq:newFEMfp) from
   either fit, by the extended discrete model (the fit plus the A1 singlets near 3ω1,
   reduced/extended.py) and by the modal model's steady state at δ′ = 0.2;
5. ``uncertainty``: what the project can measure here (modal N: 34 against 40 modes;
   transient against steady state) and the damping question of the report.

:func:`reproduce` returns the stages' results; :mod:`studies.report` assembles them into
``report.json`` and writes the report.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fem.modal import DEFAULT_MODES
from runfiles.keyed import KeyedResult



@dataclass(frozen=True)
class Settings:
    """What the report is computed from.

    Parameters
    ----------
    model
        ``modal`` (34-mode modal model, default) or ``fem`` (the full plate transient).
    mesh
        Mesh preset or file.
    modes
        Modes of the modal model (runs and the ``modal`` predictor).
    duration_us
        Length of each run (µs).
    delta_prime_from, delta_prime_to
        δ′ of the fitted run and of the predicted one (the paper: 0.1 and 0.2).
    """

    model: str = "modal"
    mesh: str = "paper"
    modes: int = DEFAULT_MODES
    duration_us: float = 30.0
    delta_prime_from: float = 0.1
    delta_prime_to: float = 0.2

    def runs(self) -> dict:
        """The three runs of Fig. comsol(c, d): key ("0.1/mode1", "0.2/mode1", "0.2/ccw")
        → (δ′, start)."""
        a, b = self.delta_prime_from, self.delta_prime_to
        return {f"{a:g}/mode1": (a, "mode1"), f"{b:g}/mode1": (b, "mode1"), f"{b:g}/ccw": (b, "ccw")}

    @property
    def fitted_key(self) -> str:
        """The key of the fitted run."""
        return f"{self.delta_prime_from:g}/mode1"

    @property
    def predicted_keys(self) -> tuple[str, str]:
        """The keys of the two runs at the predicted δ′ (mode 1 first)."""
        return f"{self.delta_prime_to:g}/mode1", f"{self.delta_prime_to:g}/ccw"

    @classmethod
    def quick(cls) -> "Settings":
        """The CI smoke test: the coarse mesh (its 34 modes keep the 1:3 resonance)."""
        return cls(mesh="coarse")

    def run_config(self, delta_prime: float, initial: str) -> dict:
        """The simulate configuration of one run (every other field at its default)."""
        return {"mesh": self.mesh, "delta_prime": delta_prime, "initial": initial,
                "duration_us": self.duration_us}


def _stage(root, name, inputs) -> KeyedResult:
    """A stage's store; a stage whose result gains a field bumps its ``schema`` input, so
    an older result is recomputed rather than read."""
    return KeyedResult(Path(root) / "stages", name, inputs)


# --- 1. the eigen study ------------------------------------------------------------------
def modes_stage(s: Settings, root, progress) -> dict:
    """ω of the six lowest modes and the Fig. comsol(a, b) picture."""
    st = _stage(root, "modes", {"mesh": s.mesh})
    done = st.load()
    if done is not None:
        return done
    from fem import eigen_study
    from meshes import load_mesh

    from .reportfigs import plot_plate_and_modes

    progress("eigen study")
    tm = load_mesh(s.mesh)
    result = eigen_study(tm, n=6)
    st.folder.mkdir(parents=True, exist_ok=True)
    figure = plot_plate_and_modes(result, st.folder / "comsol_ab.png")
    summary = result.summary()
    return st.commit({"omega_rad_per_us": [float(w) for w in result.omega_rad_per_us],
                      "omega1_over_omega0": summary["omega1_over_omega0"],
                      "n_triangles": tm.n_triangles, "figure": str(figure)})


# --- 2. the runs ----------------------------------------------------------------------
def _simulate(model: str, modes: int, values: dict, prefix: str) -> dict:
    """One run through the engines ``simulate`` uses; its summary (the simulate JSON's
    read-outs). The full plate resumes from its checkpoint where one exists."""
    from fem.config import SimulationConfig
    from fem.runs import run_plate

    cfg = SimulationConfig.from_dict(values)
    result = run_plate(cfg, prefix, model, modes if model == "modal" else None,
                       resume=None, progress=False)
    meta = result.meta
    if meta["status"] != "completed":
        raise RuntimeError(f"run {prefix} ended '{meta['status']}': {meta['message']}")
    out = dict(meta["results"])
    out.update(omega0_rad_per_us=meta["omega0_rad_per_us"],
               omega1_rad_per_us=meta["omega1_rad_per_us"], wall_s=meta["wall_s"],
               prefix=prefix)
    return out


def runs_stage(s: Settings, root, progress) -> dict:
    """The three runs (key → summary); finished runs are read back, not rerun."""
    runs = s.runs()
    stages = {key: _stage(root, "run", {"model": s.model, "modes": s.modes if s.model == "modal"
                                        else None, "config": s.run_config(*runs[key])})
              for key in runs}
    results = {k: st.load() for k, st in stages.items()}
    todo = [k for k, v in results.items() if v is None]
    for k in todo:
        stages[k].folder.mkdir(parents=True, exist_ok=True)
    jobs = {k: (s.model, s.modes, s.run_config(*runs[k]), str(stages[k].folder / "run"))
            for k in todo}
    if s.model == "fem" and len(todo) > 1:
        progress(f"{len(todo)} full-plate runs in parallel (one thread each)")
        results.update(_parallel(jobs, stages))
    else:
        for k, job in jobs.items():
            progress(f"run {k} ({s.model})")
            results[k] = stages[k].commit(_simulate(*job))
    return results


def _parallel(jobs: dict, stages: dict) -> dict:
    """Independent runs on a Dask LocalCluster (the sweep machinery: one single-threaded
    worker per core, so PARDISO/BLAS do not oversubscribe); each run is committed as soon
    as it finishes, and a killed worker's run is resumed from its checkpoint."""
    from dask.distributed import as_completed

    from sweeps import open_client

    client, cluster = open_client(n_workers=max(1, min(len(jobs), os.cpu_count() or 1)))
    try:
        futures = {client.submit(_simulate, *job, pure=False): k for k, job in jobs.items()}
        return {futures[f]: stages[futures[f]].commit(f.result()) for f in as_completed(futures)}
    finally:
        client.close()
        cluster.close()


# --- 3. the fit ----------------------------------------------------------------------
def fit_stage(s: Settings, runs: dict, root, progress) -> dict:
    """``chiral-plates fit --model extended`` of the δ′ = 0.1 run (windowed, global and
    the extended model's global fit) and its picture."""
    prefix = runs[s.fitted_key]["prefix"]
    # schema 2: the singlets' 3ω forcing is signed (fem/internal_resonance.py), which
    # changes the extended fit; an older fit is recomputed, not read
    st = _stage(root, "fit", {"run": prefix, "model": "extended", "schema": 2})
    done = st.load()
    if done is not None:
        return done
    from reduction.parameters import run_internal_resonance
    from fitting import fit_traces, load_traces
    from fitting.plot import plot_fit
    from runfiles.fitfile import save_fit

    progress("fit (windowed, global and extended)")
    traces = load_traces(prefix)
    extended = run_internal_resonance(prefix)
    result = fit_traces(traces, internal_resonance=extended["internal_resonance"],
                        delta_prime=extended["delta_prime"])
    out = {**result.to_dict(), "model": "extended", "extended": extended}
    st.folder.mkdir(parents=True, exist_ok=True)
    save_fit(st.folder / "fit.json", out)
    plot_fit(result, traces, st.folder / "fit.png")
    overlay = {"time_us": result.overlay_time_us.tolist(), "nm": result.overlay_nm.tolist()}
    return st.commit({"fit": out, "path": str(st.folder / "fit.json"),
                      "figure": str(st.folder / "fit.png"), "overlay": overlay})


# --- 4. the predictions --------------------------------------------------------------
def paper_rule(fit: dict, delta_prime_to: float, which: str = "global") -> float:
    """eq:newFEMfp: R* at ``delta_prime_to`` from the fit, δ scaled by the ratio of the δ′
    (``predict``'s rule, the fitted run's δ′ from the fit's source)."""
    from fitting import predict_steady_amplitude
    from fitting.predict import fit_parameters

    ratios = {"delta": delta_prime_to / fit["source"]["config"]["delta_prime"]}
    return float(predict_steady_amplitude(fit["R_star_nm"], fit_parameters(fit, which),
                                          ratios)["R_star_nm"])


def modal_steady_nm(mesh: str, delta_prime: float, modes: int) -> dict:
    """The chiral steady state of the modal model (mean amplitude, stability, wall)."""
    from fem.modal import modal_model

    from reduction.starts import modal_family

    from .families import steady

    out = steady(modal_family(modal_model(mesh, delta_prime, modes)))
    return {"R_star_nm": float(np.mean(out["amplitude_nm"])), "stable": out["stable"],
            "wall_s": out["wall_s"]}


def predict_stage(s: Settings, fit: dict, root, progress) -> dict:
    """Every predictor of the δ′ = 0.2 chiral amplitude (nm)."""
    st = _stage(root, "predict", {"fit": fit["path"], "mesh": s.mesh, "modes": s.modes,
                                  "delta_prime_to": s.delta_prime_to, "schema": 6})
    done = st.load()
    if done is not None:
        return done
    progress("predictions of the δ′ = 0.2 amplitude")
    f = fit["fit"]
    modal = modal_steady_nm(s.mesh, s.delta_prime_to, s.modes)
    return st.commit({"paper_rule": paper_rule(f, s.delta_prime_to, "global"),
                      "paper_rule_windowed": paper_rule(f, s.delta_prime_to, "windowed"),
                      "extended": extended_rule(f, s), "modal": modal["R_star_nm"],
                      "modal_stable": modal["stable"]})


def extended_rule(fit: dict, s: Settings) -> float:
    """The extended model's prediction (``predict`` on the ``fit --model extended``): the
    paper's rule on its global fit times the plate's resonance factor, a priori from the
    mesh (:func:`reduction.prediction.extended_prediction`)."""
    from reduction.prediction import extended_prediction

    return float(extended_prediction(fit, s.delta_prime_to / s.delta_prime_from)["R_star_nm"])


# --- 5. what the uncertainty and the damping question rest on -------------------------
def uncertainty_stage(s: Settings, root, progress) -> dict:
    """Modal truncation (34 against 40 modes, steady states at δ′ = 0.1 and 0.2) and the
    damping measurements of :func:`damping_question`."""
    st = _stage(root, "uncertainty", {"mesh": s.mesh, "modes": s.modes, "schema": 2,
                                      "delta_prime": [s.delta_prime_from, s.delta_prime_to]})
    done = st.load()
    if done is not None:
        return done
    progress("uncertainty: modal truncation, algorithmic damping, fit bias")
    n_more = s.modes + 6
    truncation = {}
    for d in (s.delta_prime_from, s.delta_prime_to):
        a, b = modal_steady_nm(s.mesh, d, s.modes), modal_steady_nm(s.mesh, d, n_more)
        truncation[f"{d:g}"] = {"modes": [s.modes, n_more], "R_star_nm": [a["R_star_nm"], b["R_star_nm"]],
                              "relative": b["R_star_nm"] / a["R_star_nm"] - 1}
    return st.commit({"modal_truncation": truncation, "damping": damping_question()})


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
    return {"epsilon_rayleigh": eps_rayleigh, "windowed_epsilon_on_exact_model": windowed,
            "windowed_bias_rel": bias["epsilon"], "windowed_bias": bias, "algorithmic": rows}


COMSOL_LIKE = {"rho_inf": 0.75, "steps_per_period": 8, "prewarp_modes": 0}
"""A generalized-α run as damped as COMSOL's could be: ρ∞ = 0.75 and a step of 8 per
period (a coarse adaptive step; COMSOL's own steps at rtol 1e-5 are not known here)."""


def damping_run_stage(s: Settings, root, progress) -> dict:
    """The full plate at δ′ = 0.1 with :data:`COMSOL_LIKE` settings, fitted: does strong
    algorithmic damping raise the fitted ε as it does the paper's?"""
    values = {**s.run_config(s.delta_prime_from, "mode1"), **COMSOL_LIKE}
    st = _stage(root, "damping-run", {"config": values})
    done = st.load()
    if done is not None:
        return done
    from fitting import fit_traces, load_traces

    progress("full-plate run with COMSOL-like generalized-α settings")
    st.folder.mkdir(parents=True, exist_ok=True)
    run = _simulate("fem", s.modes, values, str(st.folder / "run"))
    fit = fit_traces(load_traces(run["prefix"])).to_dict()
    return st.commit({"settings": COMSOL_LIKE, "mesh": s.mesh, "R_star_nm": fit["R_star_nm"],
                      "windowed_epsilon": fit["epsilon"],
                      "global_epsilon": fit["global"]["epsilon"]["value"],
                      "command": "chiral-plates simulate --mesh {} --delta-prime {} --rho-inf 0.75 "
                                 "--steps-per-period 8 --prewarp-modes 0; chiral-plates fit"
                      .format(s.mesh, s.delta_prime_from)})


# --- the workflow --------------------------------------------------------------------
def reproduce(s: Settings, root, progress=print) -> dict:
    """Every stage (cached under ``root/stages``): the results :func:`studies.report.assemble`
    turns into the report."""
    t0 = time.perf_counter()
    modes = modes_stage(s, root, progress)
    runs = runs_stage(s, root, progress)
    fit = fit_stage(s, runs, root, progress)
    predicted = predict_stage(s, fit, root, progress)
    uncertainty = uncertainty_stage(s, root, progress)
    if s.model == "fem":
        uncertainty = {**uncertainty, "damping_run": damping_run_stage(s, root, progress)}
    return {"modes": modes, "runs": runs, "fit": fit, "predicted": predicted,
            "uncertainty": uncertainty, "wall_s": time.perf_counter() - t0}
