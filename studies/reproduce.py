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

import numpy as np

from fem.modal import DEFAULT_MODES

from .reproduce_runs import simulate_run, stage_store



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
    device
        A device's run fields (:meth:`fem.device.Device.config_fields` less ``mesh`` and
        ``delta_prime``: material, σ0, prestress model, damping, the device record), or
        None for the paper's plate.
    pumped_mode
        The first mode of the pumped doublet, the runs' standing start (the paper's
        "mode 2", our mode 1; mode 3 of a ring of five).
    output_interval_us
        The runs' trace sampling where the default 0.01 µs would take fewer samples a
        period than the paper's ~11.5 (a stiffer membrane: :func:`trace_interval_us`).
    """

    model: str = "modal"
    mesh: str = "paper"
    modes: int = DEFAULT_MODES
    duration_us: float = 30.0
    delta_prime_from: float = 0.1
    delta_prime_to: float = 0.2
    device: dict | None = None
    pumped_mode: int = 1
    output_interval_us: float | None = None

    @property
    def start(self) -> str:
        """The standing start: ``mode1`` for the trimer."""
        return f"mode{self.pumped_mode}"

    def runs(self) -> dict:
        """The three runs of Fig. comsol(c, d): key ("0.1/mode1", "0.2/mode1", "0.2/ccw"
        for the trimer) → (δ′, start)."""
        a, b, m = self.delta_prime_from, self.delta_prime_to, self.start
        return {f"{a:g}/{m}": (a, m), f"{b:g}/{m}": (b, m), f"{b:g}/ccw": (b, "ccw")}

    @property
    def fitted_key(self) -> str:
        """The key of the fitted run."""
        return f"{self.delta_prime_from:g}/{self.start}"

    @property
    def predicted_keys(self) -> tuple[str, str]:
        """The keys of the two runs at the predicted δ′ (the standing start first)."""
        return f"{self.delta_prime_to:g}/{self.start}", f"{self.delta_prime_to:g}/ccw"

    def plate(self) -> dict:
        """The device's plate fields for :func:`fem.modal.modal_model` (``plate=``)."""
        from fem.device import plate_part

        return plate_part(self.device or {})[1]

    def q_factor(self):
        """The device's Q, or None (the default)."""
        return (self.device or {}).get("q_factor")

    def keyed(self, inputs: dict) -> dict:
        """A stage's inputs, with the device where there is one (the paper's keys as
        they were)."""
        return inputs if self.device is None else {**inputs, "device": self.device}

    @classmethod
    def quick(cls) -> "Settings":
        """The CI smoke test: the coarse mesh (its 34 modes keep the 1:3 resonance)."""
        return cls(mesh="coarse")

    def run_config(self, delta_prime: float, initial: str) -> dict:
        """The simulate configuration of one run (every other field at its default, or
        the device's)."""
        out = {**(self.device or {}), "mesh": self.mesh, "delta_prime": delta_prime,
               "initial": initial, "duration_us": self.duration_us}
        if self.output_interval_us is not None:
            out["output_interval_us"] = self.output_interval_us
        return out


def trace_interval_us(omega1_rad_per_us: float) -> float | None:
    """None (the default 0.01 µs) where that samples the period 2π/ω1 at least 8.5 times
    (the paper's trimer: 11.5), else a period over 12 (3 significant digits)."""
    period = 2 * np.pi / omega1_rad_per_us
    return None if period >= 0.085 else float(f"{period / 12:.3g}")


# --- 1. the eigen study ------------------------------------------------------------------
def modes_stage(s: Settings, root, progress) -> dict:
    """ω of the six lowest modes and the Fig. comsol(a, b) picture."""
    st = stage_store(root, "modes", s.keyed({"mesh": s.mesh}))
    done = st.load()
    if done is not None:
        return done
    from fem import Material, Prestress, eigen_study
    from meshes import load_mesh

    from .reportfigs import plot_plate_and_modes

    progress("eigen study")
    tm = load_mesh(s.mesh)
    plate = s.plate()
    result = eigen_study(tm, n=max(6, tm.n_regions + 1),
                         material=Material(**plate.get("material", {})),
                         prestress=Prestress(plate.get("sigma0_pa", Prestress().sigma0_pa)))
    st.folder.mkdir(parents=True, exist_ok=True)
    figure = plot_plate_and_modes(result, st.folder / "comsol_ab.png")
    summary = result.summary()
    out = {"omega_rad_per_us": [float(w) for w in result.omega_rad_per_us],
           "omega1_over_omega0": summary["omega1_over_omega0"],
           "n_triangles": tm.n_triangles, "figure": str(figure)}
    if s.device is not None:
        out.update(resonators=tm.n_regions, pumped_doublet=summary["pumped_doublet"],
                   symmetry_m=summary["symmetry_m"])
    return st.commit(out)


def pump_stage(s: Settings, root, progress) -> dict:
    """A device's two δ′ (:func:`studies.pump_levels.pump_levels`) from its a-priori
    threshold."""
    st = stage_store(root, "pump", s.keyed({"mesh": s.mesh, "delta_prime": [
        s.delta_prime_from, s.delta_prime_to]}))
    done = st.load()
    if done is not None:
        return done
    from reduction.parameters import discrete_parameters, plate_of_run

    from .pump_levels import discrete_threshold, pump_levels

    progress("a-priori threshold")
    threshold = discrete_threshold(discrete_parameters(plate_of_run(s.run_config(
        s.delta_prime_from, s.start))))
    return st.commit(pump_levels(threshold, s.delta_prime_from, s.delta_prime_to).to_dict())


# --- 2. the runs ----------------------------------------------------------------------
def runs_stage(s: Settings, root, progress) -> dict:
    """The three runs (key → summary); finished runs are read back, not rerun."""
    runs = s.runs()
    stages = {key: stage_store(root, "run", {"model": s.model, "modes": s.modes if s.model == "modal"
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
            results[k] = stages[k].commit(simulate_run(*job))
    return results


def _parallel(jobs: dict, stages: dict) -> dict:
    """Independent runs on a Dask LocalCluster (the sweep machinery: one single-threaded
    worker per core, so PARDISO/BLAS do not oversubscribe); each run is committed as soon
    as it finishes, and a killed worker's run is resumed from its checkpoint."""
    from dask.distributed import as_completed

    from sweeps import open_client

    client, cluster = open_client(n_workers=max(1, min(len(jobs), os.cpu_count() or 1)))
    try:
        futures = {client.submit(simulate_run, *job, pure=False): k for k, job in jobs.items()}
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
    st = stage_store(root, "fit", {"run": prefix, "model": "extended", "schema": 2})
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


def modal_steady_nm(mesh: str, delta_prime: float, modes: int, plate: dict | None = None,
                    q_factor: float | None = None) -> dict:
    """The chiral steady state of the modal model (mean amplitude, stability, wall)."""
    from fem.modal import modal_model

    from reduction.starts import modal_family

    from .families import steady

    out = steady(modal_family(modal_model(mesh, delta_prime, modes, q_factor, plate=plate)))
    return {"R_star_nm": float(np.mean(out["amplitude_nm"])), "stable": out["stable"],
            "wall_s": out["wall_s"]}


def predict_stage(s: Settings, fit: dict, root, progress) -> dict:
    """Every predictor of the δ′ = 0.2 chiral amplitude (nm)."""
    st = stage_store(root, "predict", s.keyed({"fit": fit["path"], "mesh": s.mesh, "modes": s.modes,
                                          "delta_prime_to": s.delta_prime_to, "schema": 6}))
    done = st.load()
    if done is not None:
        return done
    progress(f"predictions of the δ′ = {s.delta_prime_to:g} amplitude")
    f = fit["fit"]
    out, missing = {}, {}
    predictors = {"paper_rule": lambda: paper_rule(f, s.delta_prime_to, "global"),
                  "paper_rule_windowed": lambda: paper_rule(f, s.delta_prime_to, "windowed"),
                  "extended": lambda: extended_rule(f, s),
                  "modal": lambda: modal_steady_nm(s.mesh, s.delta_prime_to, s.modes, s.plate(),
                                                   s.q_factor())}
    for name, predict in predictors.items():
        try:
            value = predict()
        except (ValueError, RuntimeError) as exc:     # one predictor without an answer
            out[name], missing[name] = None, str(exc).splitlines()[0]
            continue
        if name == "modal":
            out.update(modal=value["R_star_nm"], modal_stable=value["stable"])
        else:
            out[name] = value
    if missing:
        out["missing"] = missing
    return st.commit(out)


def extended_rule(fit: dict, s: Settings) -> float:
    """The extended model's prediction (``predict`` on the ``fit --model extended``): the
    paper's rule on its global fit times the plate's resonance factor, a priori from the
    mesh (:func:`reduction.prediction.extended_prediction`)."""
    from reduction.prediction import extended_prediction

    return float(extended_prediction(fit, s.delta_prime_to / s.delta_prime_from)["R_star_nm"])


# --- 5. what the uncertainty and the damping question rest on -------------------------
def uncertainty_stage(s: Settings, root, progress) -> dict:
    """Modal truncation (34 against 40 modes, steady states at δ′ = 0.1 and 0.2; where a
    δ′ has no chiral steady state from the a-priori start, its reason under ``missing``)
    and the damping measurements of :func:`studies.reproduce_damping.damping_question`."""
    st = stage_store(root, "uncertainty", s.keyed({"mesh": s.mesh, "modes": s.modes, "schema": 3,
                                              "delta_prime": [s.delta_prime_from,
                                                              s.delta_prime_to]}))
    done = st.load()
    if done is not None:
        return done
    progress("uncertainty: modal truncation, algorithmic damping, fit bias")
    plate, q = s.plate(), s.q_factor()
    truncation = {}
    for d in (s.delta_prime_from, s.delta_prime_to):
        try:
            a = modal_steady_nm(s.mesh, d, s.modes, plate, q)
            b, n_more = _more_modes(s, d, plate, q)
        except (ValueError, RuntimeError) as exc:    # no chiral steady state to compare there
            truncation[f"{d:g}"] = {"modes": [s.modes, None], "R_star_nm": [None, None],
                                    "relative": None, "missing": str(exc).splitlines()[0]}
            continue
        truncation[f"{d:g}"] = {"modes": [s.modes, n_more], "R_star_nm": [a["R_star_nm"], b["R_star_nm"]],
                              "relative": b["R_star_nm"] / a["R_star_nm"] - 1}
    from .reproduce_damping import damping_question

    return st.commit({"modal_truncation": truncation, "damping": damping_question(q or 100.0)})


def _more_modes(s: Settings, delta_prime: float, plate, q) -> tuple:
    """The steady state on six more modes than the report's (on the first count above
    that cuts no degenerate pair): (result, modes)."""
    for n in range(s.modes + 6, s.modes + 12):
        try:
            return modal_steady_nm(s.mesh, delta_prime, n, plate, q), n
        except ValueError as exc:
            if "degenerate pair" not in str(exc):
                raise
    raise ValueError(f"every count of {s.modes + 6}–{s.modes + 11} modes cuts a degenerate pair")


# --- the workflow --------------------------------------------------------------------
def reproduce(s: Settings, root, progress=print) -> dict:
    """Every stage (cached under ``root/stages``): the results :func:`studies.report.assemble`
    turns into the report."""
    t0 = time.perf_counter()
    modes = modes_stage(s, root, progress)
    if s.device is not None:         # the standing start: a mode of the pumped doublet
        from dataclasses import replace

        pumped = modes["pumped_doublet"]
        levels = pump_stage(s, root, progress)
        s = replace(s, pumped_mode=pumped["modes"][0],
                    output_interval_us=trace_interval_us(pumped["omega_rad_per_us"]),
                    delta_prime_from=levels["delta_prime_from"],
                    delta_prime_to=levels["delta_prime_to"])
    runs = runs_stage(s, root, progress)
    fit = fit_stage(s, runs, root, progress)
    predicted = predict_stage(s, fit, root, progress)
    uncertainty = uncertainty_stage(s, root, progress)
    if s.model == "fem":
        from .reproduce_damping import damping_run_stage

        uncertainty = {**uncertainty, "damping_run": damping_run_stage(s, root, progress)}
    return {"modes": modes, "runs": runs, "fit": fit, "predicted": predicted,
            "uncertainty": uncertainty, "wall_s": time.perf_counter() - t0, "settings": s,
            **({"pump_levels": levels} if s.device is not None else {})}
