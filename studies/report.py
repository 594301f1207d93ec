"""The reproduce report: ``report.json`` (a contract), ``report.md`` (the human summary)
and the comparison with the paper's own finite-element numbers.

The paper's numbers come from one COMSOL model on a 2490-triangle mesh (the paper's
header); :data:`PAPER` quotes them with the equation or line they come from.
"""
from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import numpy as np

from runfiles import atomic_write

PAPER = {
    "omega0_rad_per_us": 52.607,         # app:comsolfit, before eq:omegafromcomsol
    "omega1_over_omega0": 1.04297,       # eq:omegafromcomsol
    "omega3_rad_per_us": 76.67,          # Fig. comsol(b) caption
    "R_star_nm": 2.56824,                # app:comsolfit, sub:rescale
    "alpha": 0.05874, "delta": 0.09677, "epsilon": 0.01318,   # eq:comsolfitparams
    "predicted_R_star_nm_0.2": 3.6904,   # after eq:newFEMfp
    "simulated_R_star_nm_0.2": 3.6856,
    "prediction_error_rel": 3.6904 / 3.6856 - 1,   # "within 0.13 %"
    "n_triangles": 2490,
}

MESH_UNCERTAINTY = {"paper": {"0.1": 0.0007, "0.2": 0.0010}}
"""Relative change of the modal steady amplitude from ``paper`` to ``fine`` (measured:
docs/modal.md, 34 modes, 2.5410 → 2.5427 nm and 3.5651 → 3.5688 nm); the full plate's
step error at the default step is below 0.1 % (docs/transient.md, Richardson)."""
STEP_UNCERTAINTY = 0.001

DAMPING_RUN_COARSE = {"settings": {"rho_inf": 0.75, "steps_per_period": 8, "prewarp_modes": 0},
                      "mesh": "coarse", "R_star_nm": 2.71299, "windowed_epsilon": 0.0085332,
                      "global_epsilon": 0.0102411,
                      "command": "chiral-plates simulate --mesh coarse --delta-prime 0.1 "
                                 "--duration-us 30 --rho-inf 0.75 --steps-per-period 8 "
                                 "--prewarp-modes 0 -o R; chiral-plates fit R (87 s)"}
"""The full-plate run with COMSOL-like generalized-α settings, measured once on ``coarse``
(docs/reproduce.md); a ``--model fem`` report measures it on its own mesh instead."""


CAUSES = {
    "omega0": "the paper's 2490-triangle mesh is 0.9 % stiff (its header); this value is "
              "converged to 1e-5 (`chiral-plates modes --mesh paper --convergence`)",
    "omega_ratios": "the paper's mesh, bounded: every input of its table and its geometry "
                    "moves ω1/ω0 and ω3/ω0 the same way (ω3/ω0 by 0.13 of ω1/ω0), so none "
                    "gives the paper's pair (−0.59 %, +0.42 % from here); a coarse ungraded "
                    "mesh of P2 elements gives that sign pattern (+0.09 %, −0.06 %, +0.03 % "
                    "in ω0, ω1/ω0, ω3/ω0 on 2538 triangles) "
                    "(`python benchmarks/omega_sensitivity.py`)",
    "amplitudes": "the 1:3 internal resonance with the A1 singlet (mode 30): without it "
                  "(12 modes) the plate gives 2.5564 and 3.6526 nm, within 0.5 % and 0.9 % "
                  "of the paper's, and the paper's rule holds to +0.07 % (windowed fit "
                  "−0.24 %) as the paper's to +0.13 % "
                  "(`chiral-plates reproduce --modes 12`, docs/modal.md); the prestress "
                  "model bounds them too (see α, δ); its ω's and ε "
                  "matched, the plate gives 2.4997 and 3.6542 nm "
                  "(`chiral-plates reproduce --device "
                  "examples/devices/trimer-paper-matched.toml`)",
    "alpha_delta": "the rest, bounded by the prestress model: with the modulation acting "
                   "on w alone (`prescribed`: no in-plane redistribution, a region keeps all "
                   "of its modulation) the windowed α, δ are 0.06052, 0.09361 and R*(0.1) "
                   "2.6831 nm, with the `equilibrated` default 0.05586, 0.08732 and 2.5420: "
                   "the paper's lie between (`chiral-plates reproduce --device FILE` with "
                   "`[prestress] model = \"prescribed\"`, docs/reproduce.md)",
    "epsilon": "the paper's windowed ε is what its procedure reads from a decay rate 1.53× "
               "its ω/Q (see 'Damping' below); with Q = 65 this plate's windowed ε is "
               "0.01358 (`chiral-plates reproduce --device "
               "examples/devices/trimer-paper-matched.toml`)",
    "prediction_error": "the 1:3 internal resonance lowers the plate's chiral amplitude "
                        "below the three-oscillator rule; without it (12 modes) the rule "
                        "holds to +0.07 % on the global fit and −0.24 % on the windowed one, "
                        "the paper's +0.13 % (`chiral-plates reproduce --modes 12`)",
    "end_state": "a basin, not a bifurcation: the δ′ = 0.2 plate is multistable, and the "
                 "paper's start ends chiral at Q = 50 and 65, non-chiral at Q ≥ 80 "
                 "(`chiral-plates sweep examples/basin-q.toml`, docs/maps.md); at Q = 65, "
                 "with the paper's ε, it ends chiral (`chiral-plates reproduce --device "
                 "examples/devices/trimer-paper-matched.toml`)",
}
"""The measured cause of each difference in the report's table (docs/reproduce.md,
"Against the paper"), each with the command that measured it."""


def _chiral_reference(runs: dict, keys) -> str | None:
    """The chiral δ′ = 0.2 run the predictions are judged against (mode 1 first)."""
    for key in keys:
        if runs[key]["end_state"]["state"] == "chiral":
            return key
    return None


def run_amplitude_nm(summary: dict) -> float:
    """A run's R*: the mean over the three centroids of its steady amplitudes (nm)."""
    return float(np.mean(summary["steady_amplitude_nm"]))


def assemble(s, stages: dict) -> dict:
    """report.json from the settings and :func:`studies.reproduce.reproduce`'s stages: the
    contract keys and what report.md is written from."""
    from dynamics.linsolve import backend_name

    s = stages.get("settings", s)            # with the device's pumped mode
    modes, runs, fit = stages["modes"], stages["runs"], stages["fit"]
    predicted, uncertainty = stages["predicted"], stages["uncertainty"]
    f = fit["fit"]
    r_star = {k: run_amplitude_nm(v) for k, v in runs.items()}
    ref = _chiral_reference(runs, s.predicted_keys)
    preds = {k: predicted[k] for k in ("paper_rule", "paper_rule_windowed", "extended", "modal")}
    errors = {k: (v / r_star[ref] - 1 if ref and v is not None else None)
              for k, v in preds.items()}
    device = {} if s.device is None else {
        "device": {"name": s.device["device"].get("name"), "resonators": modes["resonators"],
                   "pumped_doublet": modes["pumped_doublet"], "symmetry_m": modes["symmetry_m"],
                   "file": s.device["device"]},
        "predictors_missing": predicted.get("missing", {}),
        "pump_levels": stages["pump_levels"]}
    return {**device,
        "model": s.model, "mesh": s.mesh, "settings": asdict(s),
        "omega_rad_per_us": modes["omega_rad_per_us"],
        "omega1_over_omega0": modes["omega1_over_omega0"], "n_triangles": modes["n_triangles"],
        "R_star_nm": r_star,
        "amplitudes_nm": {k: v["steady_amplitude_nm"] for k, v in runs.items()},
        "end_state": {k: v["end_state"]["state"] for k, v in runs.items()},
        "direction": {k: v["end_state"].get("direction") for k, v in runs.items()},
        "phase_steps_rad": {k: v["phase_steps_rad"] for k, v in runs.items()},
        "fit": {"alpha": f["alpha"], "delta": f["delta"], "epsilon": f["epsilon"],
                "omega": f["omega"], "R_star_nm": f["R_star_nm"], "global": f["global"]},
        f"predicted_R_star_nm_{s.delta_prime_to:g}": preds, "prediction_error_rel": errors,
        "predicted_key": f"predicted_R_star_nm_{s.delta_prime_to:g}",
        "run_keys": {"fitted": s.fitted_key, "predicted": list(s.predicted_keys)},
        "prediction_reference": ref, "uncertainty": uncertainty,
        "paper": PAPER, "sparse_solver": backend_name(),
        "files": {"comsol_ab": modes["figure"], "fit": fit["path"], "fit_figure": fit["figure"],
                  "runs": {k: v["prefix"] for k, v in runs.items()}},
        "overlay": fit["overlay"], "wall_s": stages["wall_s"],
    }


def write_report(report: dict, out: Path) -> list[Path]:
    """report.json, report.md and the figures of Fig. comsol(c, d) into ``out``."""
    from .reportfigs import plot_comsol_c, plot_comsol_d

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    figs = [plot_comsol_c(report, out / "comsol_c.png"), plot_comsol_d(report, out / "comsol_d.png")]
    ab = out / "comsol_ab.png"
    atomic_write(ab, lambda tmp: Path(tmp).write_bytes(Path(report["files"]["comsol_ab"]).read_bytes()))
    payload = {k: v for k, v in report.items() if k != "overlay"}
    payload["files"] = dict(report["files"], comsol_ab=str(ab), comsol_c=str(figs[0]),
                            comsol_d=str(figs[1]))
    js = atomic_write(out / "report.json",
                      lambda tmp: Path(tmp).write_text(json.dumps(payload, indent=1, allow_nan=False)))
    md = atomic_write(out / "report.md", lambda tmp: Path(tmp).write_text(markdown(payload)))
    return [js, md, ab, *figs]


def _pct(x) -> str:
    return "—" if x is None else f"{100 * x:+.2f} %"


def uncertainty_of(report: dict, delta_prime: str) -> float:
    """Relative uncertainty of a headline amplitude at δ′ (0.1 or 0.2): mesh, step (full
    plate) and modal truncation added in quadrature, as measured (the truncation left out
    where it could not be measured: the report names why)."""
    u = (report["uncertainty"]["modal_truncation"][delta_prime]["relative"] or 0.0) ** 2
    u += MESH_UNCERTAINTY.get(report["mesh"], {}).get(delta_prime, 0.0) ** 2
    if report["model"] == "fem":
        u += STEP_UNCERTAINTY ** 2
    return u ** 0.5


def _table(r: dict) -> list[str]:
    p, f, w = r["paper"], r["fit"], r["omega_rad_per_us"]
    bias = r["uncertainty"]["damping"]["windowed_bias"]
    ref = r["prediction_reference"]
    sim = r["R_star_nm"][ref] if ref else None
    end = {k: r["end_state"][k] for k in r["run_keys"]["predicted"]}
    rows = [
        ("ω0 (rad/µs)", p["omega0_rad_per_us"], w[0], CAUSES["omega0"]),
        ("ω1/ω0", p["omega1_over_omega0"], r["omega1_over_omega0"], CAUSES["omega_ratios"]),
        ("ω3 (rad/µs)", p["omega3_rad_per_us"], w[3], CAUSES["omega_ratios"]),
        ("R* at δ′ = 0.1 (nm)", p["R_star_nm"], f["R_star_nm"], CAUSES["amplitudes"]),
        ("α (1/R*²), windowed", p["alpha"], f["alpha"],
         f"the paper's procedure reads α {_pct(bias['alpha'])} on exact discrete traces; "
         + CAUSES["alpha_delta"]),
        ("δ, windowed", p["delta"], f["delta"],
         f"the paper's procedure reads δ {_pct(bias['delta'])} on exact discrete traces; "
         + CAUSES["alpha_delta"]),
        ("ε, windowed", p["epsilon"], f["epsilon"], CAUSES["epsilon"]),
        ("predicted R*(0.2) (nm), paper's rule", p["predicted_R_star_nm_0.2"],
         r[r["predicted_key"]]["paper_rule_windowed"], "the paper's rule on the windowed fit: "
         "its inputs' causes are those above"),
        ("simulated chiral R*(0.2) (nm)", p["simulated_R_star_nm_0.2"], sim,
         (f"run {ref}; " if ref else "no chiral δ′ = 0.2 run; ") + CAUSES["amplitudes"]),
        ("prediction error", _pct(p["prediction_error_rel"]),
         _pct(r["prediction_error_rel"]["paper_rule_windowed"]), CAUSES["prediction_error"]),
        ("end state at δ′ = 0.2 from the paper's start", "chiral", end[r["run_keys"]["predicted"][0]],
         CAUSES["end_state"]),
    ]
    out = ["| quantity | paper (COMSOL) | this run | cause of the difference |", "|---|---|---|---|"]
    for name, a, b, why in rows:
        fa = a if isinstance(a, str) else f"{a:.6g}"
        fb = b if isinstance(b, str) else ("—" if b is None else f"{b:.6g}")
        out.append(f"| {name} | {fa} | {fb} | {why} |")
    return out


def _damping(r: dict) -> list[str]:
    d = r["uncertainty"]["damping"]
    eps = r["fit"]["epsilon"]
    g = r["fit"]["global"]["epsilon"]
    lines = [
        f"The Rayleigh damping gives ε = ω/Q = {d['epsilon_rayleigh']:.5f} "
        f"(Q = {d.get('q_factor', 100.0):g} at ω1). "
        f"This run's windowed fit reads ε = {eps:.5f} ({_pct(eps / d['epsilon_rayleigh'] - 1)}), "
        f"its global fit {g['value']:.5f} ± {g['stderr']:.1g}. On synthetic traces of the exact "
        f"discrete model with ε = ω/Q, the windowed procedure reads "
        f"{d['windowed_epsilon_on_exact_model']:.5f} ({_pct(d['windowed_bias_rel'])}): the low "
        "windowed ε here is the procedure's own bias, not the plate's damping.",
        "",
        f"The paper's windowed ε = {r['paper']['epsilon']} is "
        f"{_pct(r['paper']['epsilon'] / d['epsilon_rayleigh'] - 1)} "
        "of ω/Q; with the same bias its run's true decay rate would be "
        f"{r['paper']['epsilon'] / (1 + d['windowed_bias_rel']) / d['epsilon_rayleigh']:.2f}× ω/Q. "
        "Generalized-α adds, at ω1 (ε_num = 2(−ln|λ|)/(ω0Δt)):",
        "", "| ρ∞ | steps per period | ε_num | ε_num/(ω/Q) |", "|---|---|---|---|"]
    for row in d["algorithmic"]:
        lines.append(f"| {row['rho_inf']} | {row['steps_per_period']} | {row['epsilon_num']:.2e} | "
                     f"{row['epsilon_num'] / d['epsilon_rayleigh']:.3f} |")
    run = r["uncertainty"].get("damping_run", DAMPING_RUN_COARSE)
    where = ("run by this report" if "damping_run" in r["uncertainty"]
             else "measured once for docs/reproduce.md")
    lines += ["", f"A full-plate δ′ = 0.1 run on `{run['mesh']}` with ρ∞ = "
              f"{run['settings']['rho_inf']} and {run['settings']['steps_per_period']} steps per "
              f"period, {where} (`{run['command']}`), fits windowed ε = "
              f"{run['windowed_epsilon']:.5f} and global ε = {run['global_epsilon']:.5f}: no "
              f"higher than this report's run (windowed {eps:.5f}, global {g['value']:.5f}). Why "
              "the measured decay does not follow the table (the undamped oscillator's) is not "
              "measured here. So COMSOL-like algorithmic damping does not produce the paper's "
              "high ε on this evidence; its cause stays open (the paper's ω1/ω0 moves ω/Q by "
              "0.6 %)."]
    return lines


def markdown(r: dict) -> str:
    """report.md from the report dict."""
    ref = r["prediction_reference"]
    fitted, predicted = r["run_keys"]["fitted"], r["run_keys"]["predicted"]
    d0, d1 = fitted.split("/")[0], predicted[0].split("/")[0]
    u1, u2 = uncertainty_of(r, d0), uncertainty_of(r, d1)
    rs = r["R_star_nm"]
    lines = [f"# chiral-plates reproduce: {r['model']} model on `{r['mesh']}` "
             f"({r['n_triangles']} triangles)", "",
             f"Wall time {r['wall_s']:.0f} s; sparse solver {r['sparse_solver']}.", "",
             "## The plate and its modes (Fig. comsol(a, b))", "", "![plate and modes](comsol_ab.png)", "",
             "ω (rad/µs): " + ", ".join(f"{w:.4f}" for w in r["omega_rad_per_us"]), "",
             f"## δ′ = {d0} from " + ("mode 2 (the paper's start)" if fitted.endswith("/mode1")
                                      else f"mode {fitted.split('/mode')[1]} (pumped doublet)")
             + " and the fit (Fig. comsol(c))", "",
             "![delta' = 0.1](comsol_c.png)", "",
             f"R* = {rs[fitted]:.4f} nm ± {100 * u1:.2f} %, "
             f"end state **{r['end_state'][fitted]}**. "
             f"Fit: windowed α = {r['fit']['alpha']:.5g}, δ = {r['fit']['delta']:.5g}, "
             f"ε = {r['fit']['epsilon']:.5g}; global " + ", ".join(
                 f"{n} = {r['fit']['global'][n]['value']:.5g} ± {r['fit']['global'][n]['stderr']:.1g}"
                 for n in ("alpha", "delta", "epsilon")) + ".", "",
             f"## δ′ = {d1}: which start reached which state (Fig. comsol(d))", "",
             "![delta' = 0.2](comsol_d.png)", ""]
    for k in predicted:
        start = ("the ccw chiral mode" if k.endswith("ccw") else "mode 2 of the paper (our mode 1)"
                 if k.endswith("/mode1") else f"mode {k.split('/mode')[1]} (pumped doublet)")
        lines.append(f"* from {start}: **{r['end_state'][k]}**, amplitudes "
                     + " / ".join(f"{a:.4f}" for a in _amps(r, k)) + " nm, phase steps "
                     + " / ".join(f"{p:.3f}" for p in r["phase_steps_rad"][k]) + " rad")
    lines += ["", f"Chiral δ′ = {d1} amplitude: **{rs[ref]:.4f} nm ± {100 * u2:.2f} %** (run {ref})."
              if ref else f"No δ′ = {d1} run ended chiral.", "",
              f"| predictor | R*({d1}) (nm) | error |", "|---|---|---|"]
    missing = r.get("predictors_missing", {})
    for k, v in r[r["predicted_key"]].items():
        lines.append(f"| {k} | {'—' if v is None else f'{v:.4f}'} | "
                     f"{_pct(r['prediction_error_rel'][k]) if v is not None else missing.get(k, '')} |")
    lines += ["", "paper_rule: eq:newFEMfp on the global fit (`chiral-plates predict`); "
              "paper_rule_windowed: the same on the paper's windowed fit; extended: the rule on the "
              "extended model's global fit times the plate's resonance factor, a priori from the "
              "resonators, the modes near 3ω1 and the first higher doublet (`fit --model "
              "extended`, then `predict`'s R_star_nm; docs/modal.md); modal: the modal model's "
              "own chiral steady state (shooting, docs/steady.md).",
              *(["", "## The device", "", *_device(r)] if "device" in r else []),
              # the paper's numbers are a trimer's: compared for any three-resonator plate
              *(["", "## Against the paper", "", *_table(r), "", "## Damping", "", *_damping(r)]
                if r.get("device", {}).get("resonators", 3) == 3
                and r.get("pump_levels", {}).get("rule", "paper") == "paper" else []), "",
              "## Uncertainty", "",
              "Each ± above adds in quadrature: the modal truncation measured here (" + ", ".join(
                  f"δ′ = {d}: {m['modes'][0]} → {m['modes'][1]} modes {_pct(m['relative'])}"
                  if m["relative"] is not None else f"δ′ = {d}: not measured, {m['missing']}"
                  for d, m in r["uncertainty"]["modal_truncation"].items())
              + "), the mesh (`paper` → `fine`, docs/modal.md) and, for the full plate, the "
              "step (docs/transient.md).", ""]
    return "\n".join(lines)


def _device(r: dict) -> list[str]:
    """The device section of a report on another device than the paper's."""
    d = r["device"]
    p = d["pumped_doublet"]
    return [f"Device `{d['name']}`: {d['resonators']} resonators; C_N labels of the modes "
            f"{d['symmetry_m']}; pumped doublet m = {p['m']} (modes {p['modes'][0]}, "
            f"{p['modes'][1]}, ω1 = {p['omega_rad_per_us']:.5f} rad/µs), the runs' standing "
            f"start mode {p['modes'][0]}. The paper's numbers are the trimer's: they are "
            "compared below for a three-resonator device only (docs/devices.md, "
            "docs/rings.md).", "", _levels(r["pump_levels"]), "",
            "```json", json.dumps(d["file"], indent=1, ensure_ascii=False), "```"]


def _levels(p: dict) -> str:
    """Which δ′ the runs are at, and why (studies/pump_levels.py)."""
    th = p["threshold_delta_prime"]
    if p["rule"] == "paper":
        return (f"The a-priori threshold is δ′_th = {th:.4g}: the paper's δ′ = "
                f"{p['delta_prime_from']:g} ({p['delta_prime_from'] / th:.1f} δ′_th) and "
                f"{p['delta_prime_to']:g} are kept.")
    return (f"**δ′ = 0.1 is below {p['near']:g} × this device's a-priori threshold "
            f"δ′_th = {th:.4g}**: the runs are at δ′ = {p['delta_prime_from']:g} and "
            f"{p['delta_prime_to']:g} ({p['paper_multiple']:g} and "
            f"{2 * p['paper_multiple']:g} δ′_th, the multiples of the paper's trimer), and the "
            "paper's table is not compared.")


def _amps(r: dict, key: str) -> list[float]:
    return r["amplitudes_nm"][key]
