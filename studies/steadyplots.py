"""Files of the steady-state commands: tidy CSVs and the plots people look at."""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from runfiles import atomic_write

from .figures.common import pyplot, save

COLOURS = {"chiral": "tab:red", "non-chiral": "tab:blue"}


def write_curve_csv(path, curves: dict) -> Path:
    """One row per branch point: parameter, amplitude of each region, stable, branch, and
    whether a fold lies between it and the next point."""
    def write(tmp):
        with open(tmp, "w", newline="") as fh:
            out = csv.writer(fh)
            n = max(len(r["amplitude"]) for c in curves.values() for r in c["rows"])
            out.writerow(["parameter"] + [f"amplitude_{j}" for j in range(n)]
                         + ["stable", "branch", "fold", "max_multiplier_abs"])
            for name, c in curves.items():
                ps = [r["parameter"] for r in c["rows"]]
                for i, r in enumerate(c["rows"]):
                    nxt = ps[i + 1] if i + 1 < len(ps) else ps[i]
                    fold = any(min(ps[i], nxt) <= f <= max(ps[i], nxt) for f in c["folds"]) \
                        and i + 1 < len(ps)
                    out.writerow([f"{r['parameter']:.10g}"] + [f"{a:.10g}" for a in r["amplitude"]]
                                 + [r["stable"], name, fold, f"{r['max_multiplier_abs']:.8g}"])
    return atomic_write(path, write)


def _segments(rows):
    """Runs of consecutive points of equal stability (each run shares its end points)."""
    out, start = [], 0
    for i in range(1, len(rows) + 1):
        if i == len(rows) or rows[i]["stable"] != rows[start]["stable"]:
            out.append((rows[start]["stable"], rows[max(start - 1, 0):i]))
            start = i
    return out


def transient_marks(runs, parameter: str) -> list:
    """(parameter value, steady amplitudes in nm) of each run prefix in ``runs``, to mark
    on a continuation plot; read before the continuation runs, so a missing run or one
    without a steady amplitude is refused (ValueError naming it) before any work."""
    from runfiles import read_run

    marks = []
    for run in runs:
        rec = read_run(run)
        amp = rec.meta.get("results", {}).get("steady_amplitude_nm")
        if not amp:
            state = rec.meta.get("results", {}).get("end_state", {}).get("state", "unknown")
            raise ValueError(f"{run}: no steady amplitude to mark (its end state: {state})")
        key = {"delta-prime": "delta_prime", "q-factor": "q_factor"}.get(parameter)
        x = rec.meta.get("config", {}).get(key) if key else \
            rec.meta["gamma_rad_per_us"] / (2 * rec.meta["omega1_rad_per_us"])
        marks.append((float(x), [float(a) for a in amp]))
    return marks


def plot_continuation(path, curves: dict, parameter: str, model: str, transients=(),
                      reference=None, span=None) -> Path:
    """Amplitude against the parameter: stable solid, unstable dashed, folds marked,
    transient end states (:func:`transient_marks`) as markers, an optional reference
    curve (x, y, label), and the zero state over ``span`` where a branch met it."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 5))
    zero = next((c["zero_state_at"] for c in curves.values() if c.get("zero_state_at")), None)
    if zero is not None and span is not None:
        below, above = (span[0], zero), (zero, span[1])
        if parameter == "q-factor":
            below, above = above, below          # the zero state is stable at low Q
        ax.plot(below, [0, 0], color="gray", lw=1.5, label="zero state: stable")
        ax.plot(above, [0, 0], color="gray", lw=1.5, ls="--", label="zero state: unstable")
    for name, c in curves.items():
        for stable, rows in _segments(c["rows"]):
            p = [r["parameter"] for r in rows]
            amps = np.array([r["amplitude"] for r in rows])
            for j in range(amps.shape[1]):
                ax.plot(p, amps[:, j], color=COLOURS[name], ls="-" if stable else "--",
                        lw=1.8 if j == 0 else 0.9, alpha=1 if j == 0 else 0.6)
        for f in c["folds"]:
            ax.axvline(f, color=COLOURS[name], lw=0.5, ls=":")
        ax.plot([], [], color=COLOURS[name], label=f"{name}: stable")
        ax.plot([], [], color=COLOURS[name], ls="--", label=f"{name}: unstable")
    if reference is not None:
        ax.plot(reference[0], reference[1], "k-.", lw=1.2, label=reference[2])
    for x, amp in transients:
        ax.plot([x] * len(amp), amp, "ko", ms=5, mfc="none")
    if transients:
        ax.plot([], [], "ko", mfc="none", label="transient end states")
    unit = "nm" if model == "modal" else "(dimensionless)"
    ax.set_xlabel({"delta-prime": "δ′" if model == "modal" else "δ", "detuning": "Γ/2ω1",
                   "q-factor": "Q"}[parameter])
    ax.set_ylabel(f"steady amplitude {unit}")
    ax.legend(fontsize=8)
    ax.set_title(f"{model} model: steady-state branches (Floquet stability)", fontsize=10)
    fig.tight_layout()
    return save(fig, path)


def write_tongue_csv(path, result: dict) -> Path:
    """One row per (detuning, δ′): the threshold, the discrete threshold, the chiral
    amplitude (empty where none was found) and whether that chiral state is stable."""
    def write(tmp):
        with open(tmp, "w", newline="") as fh:
            out = csv.writer(fh)
            out.writerow(["detuning", "delta_prime", "threshold_delta_prime",
                          "discrete_threshold_delta_prime", "amplitude", "stable",
                          "unstable_zero_state"])
            for r in result["rows"]:
                for d, a, ok in zip(result["delta_prime"], r["amplitude_nm"], r["stable"]):
                    th = r["threshold_delta_prime"]
                    out.writerow([f"{r['detuning']:.8g}", f"{d:.8g}",
                                  "" if th is None else f"{th:.8g}",
                                  f"{r['discrete_threshold_delta_prime']:.8g}",
                                  "" if a is None else f"{a:.8g}", "" if ok is None else ok,
                                  th is not None and d > th])
    return atomic_write(path, write)


def plot_tongue(path, result: dict, model: str) -> Path:
    """The tongue: amplitude as colour inside, the threshold and the discrete boundary."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 5))
    det = np.array([r["detuning"] for r in result["rows"]])
    dps = np.array(result["delta_prime"])
    amp = np.array([[np.nan if a is None or not ok else a
                     for a, ok in zip(r["amplitude_nm"], r["stable"])] for r in result["rows"]])
    unstable = np.array([[ok is False for ok in r["stable"]] for r in result["rows"]], float)
    mesh = ax.pcolormesh(det, dps, amp.T, shading="nearest", cmap="viridis")
    if unstable.any():      # chiral state found but unstable (grey): no steady chiral motion
        ax.pcolormesh(det, dps, np.where(unstable.T > 0, 1.0, np.nan), shading="nearest",
                      cmap="Greys", vmin=0, vmax=2.5)
        ax.plot([], [], "s", color="0.6", label="chiral state unstable")
    fig.colorbar(mesh, ax=ax, label="chiral steady amplitude" + (" (nm)" if model == "modal" else ""))
    th = np.array([np.nan if r["threshold_delta_prime"] is None else r["threshold_delta_prime"]
                   for r in result["rows"]])
    ax.plot(det, th, "w-", lw=2, label="threshold (Floquet of the zero state)")
    ax.plot(det, [r["discrete_threshold_delta_prime"] for r in result["rows"]], "r--", lw=1.5,
            label="discrete model, averaged: 2ω√(ε² + Δγ²)")
    ax.set_xlabel("Γ/2ω1" if model == "modal" else "γ/2ω")
    ax.set_ylabel("δ′" if model == "modal" else "δ")
    ax.set_ylim(dps.min(), dps.max())
    ax.legend(fontsize=8, loc="upper center")
    ax.set_title(f"{model} model: parametric-instability tongue", fontsize=10)
    fig.tight_layout()
    return save(fig, path)


FEM_COLUMNS = ("parameter", "modal_parameter", "amplitude_nm", "modal_amplitude_nm",
               "fundamental_nm", "modal_fundamental_nm", "centroid_fundamental_spread",
               "curve_distance", "stable",
               "modal_stable", "max_multiplier_abs", "modal_max_multiplier_abs",
               "third_harmonic_nm", "iterations", "jacobian_products", "residual", "rejected_steps",
               "wall_s")


def write_fem_curve_csv(path, result: dict) -> Path:
    """One row per full-plate branch point (``continuation --model fem``): δ′, its amplitude
    (nm) and stability beside those of the nearest point of the modal branch (``modal_*``),
    its distance from the modal curve, the 3ω content, the corrector's work."""
    def write(tmp):
        with open(tmp, "w", newline="") as fh:
            out = csv.writer(fh)
            out.writerow(FEM_COLUMNS)
            for r in result["rows"]:
                out.writerow([r[k] for k in FEM_COLUMNS])
    atomic_write(Path(path), write)
    return Path(path)


def plot_fem_continuation(path, result: dict, mesh: str) -> Path:
    """The modal branch's fundamental (line: stable solid, unstable dashed) and the full
    plate's own branch (points filled: stable, open: unstable), the folds of each (dotted),
    with each full-plate point's distance from the modal curve below."""
    plt = pyplot()
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True,
                                 gridspec_kw={"height_ratios": [3, 1]})
    fund = dict(zip(range(len(result["modal_rows"])), result["modal_curve"]))
    modal = [{**r, "fundamental": fund[i][1]} for i, r in enumerate(result["modal_rows"])]
    for stable, rows in _segments(modal):
        ax.plot([r["parameter"] for r in rows], [r["fundamental"] for r in rows],
                color="tab:red", ls="-" if stable else "--", lw=1.2)
    ax.plot([], [], color="tab:red", label=f"modal model ({result['modal_modes']} modes): stable")
    ax.plot([], [], color="tab:red", ls="--", label="modal model: unstable")
    rows = result["rows"]
    ax.plot([r["parameter"] for r in rows], [r["fundamental_nm"] for r in rows], "k-", lw=0.6)
    for stable in (True, False):
        sel = [r for r in rows if r["stable"] == stable]
        ax.plot([r["parameter"] for r in sel], [r["fundamental_nm"] for r in sel], "ko",
                mfc="k" if stable else "none", ms=5,
                label=f"full plate, harmonic balance: {'stable' if stable else 'unstable'}")
    for f in result["folds"]:
        ax.axvline(f, color="tab:red", lw=0.5, ls=":")
    for f in result["fem_folds"]:
        ax.axvline(f, color="k", lw=0.5, ls=":")
    ax.set_ylabel("chiral state: ω amplitude at the centroids (nm)")
    ax.legend(fontsize=8)
    ax.set_title(f"`{mesh}`: the full plate's chiral branch (harmonics "
                 f"{', '.join(map(str, result['harmonics']))})", fontsize=10)
    bx.semilogy([r["parameter"] for r in rows], [100 * max(r["curve_distance"], 1e-6) for r in rows],
                "ko", ms=4)
    bx.set_xlabel("δ′")
    bx.set_ylabel("distance from the\nmodal curve (%)")
    fig.tight_layout()
    return save(fig, path)
