"""The pictures of the reproduce report, laid out like the paper's Fig. comsol.

(a, b): the plate with its N regions coloured by modulation phase 2πj/N, the in-phase
mode and the pumped doublet; (c): the δ′ = 0.1 centroid traces, zoomed early and late, with
the reduced-equation overlay of the fit; (d): the δ′ = 0.2 traces with the predicted
amplitude as a thick line.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from runfiles import read_run

from .figures.common import pyplot, save

COLORS = ("tab:blue", "tab:green", "tab:orange")   # region j's colour in every panel


def color(j: int):
    """Region j's colour: the trimer's three, then matplotlib's cycle for a larger ring."""
    return COLORS[j] if j < len(COLORS) else f"C{j % 10}"


def plot_plate_and_modes(result, path) -> Path:
    """Fig. comsol(a, b) from an eigen study of six or more modes."""
    from matplotlib.tri import Triangulation

    plt = pyplot()
    tm = result.operators.trimesh
    m, g = tm.mesh, tm.geometry
    tri = Triangulation(m.p[0], m.p[1], m.t.T)
    fig, axes = plt.subplots(1, 4, figsize=(13, 3.6))
    phase = 2 * np.pi * tm.region / tm.n_regions
    axes[0].tripcolor(tri, facecolors=phase, cmap="twilight", vmin=0, vmax=2 * np.pi,
                      edgecolors="none")
    axes[0].set_title(f"(a) regions: modulation phase 2πj/{tm.n_regions}", fontsize=9)
    for j, c in enumerate(g.region_centroids):
        axes[0].annotate(f"j = {j}", c, ha="center", fontsize=8, color="w")
    w = result.omega_rad_per_us
    pair = result.pumped or (1, 2)
    for i, ax in zip((0, *pair), axes[1:]):
        v = result.vertex_values(result.modes[:, i])
        v = v / np.abs(v).max()
        ax.tripcolor(tri, v, cmap="RdBu_r", shading="gouraud", vmin=-1, vmax=1)
        ax.set_title(f"(b) mode {i}: ω = {w[i]:.3f} rad/µs", fontsize=9)
    for ax in axes:
        for a, b in g.cuts:
            ax.plot([a[0], b[0]], [a[1], b[1]], "k-", lw=0.8)
        ax.set_aspect("equal")
        ax.set_axis_off()
    a, b = pair
    nxt = f"next mode ω{b + 1} = {w[b + 1]:.2f} rad/µs " if b + 1 < len(w) else ""
    fig.suptitle(f"{tm.name} mesh, {tm.n_triangles} triangles; {nxt}"
                 f"(split of modes {a}, {b}: {abs(w[b] - w[a]) / w[a]:.1e})", fontsize=10)
    fig.tight_layout()
    return save(fig, path)


def _traces(ax, run, lw=0.4):
    for j, w in enumerate(run.w_nm):
        ax.plot(run.time_us, w, color=color(j), lw=lw, label=f"region {j}")


def plot_comsol_c(report: dict, path) -> Path:
    """Fig. comsol(c): the δ′ = 0.1 traces, zooms of the first and last 1 µs, the
    reduced-equation overlay (global-fit parameters)."""
    plt = pyplot()
    key = report["run_keys"]["fitted"]
    run = read_run(report["files"]["runs"][key])
    t = run.time_us
    fig = plt.figure(figsize=(10, 6))
    top = fig.add_subplot(2, 1, 1)
    _traces(top, run, 0.3)
    ov = report["overlay"]
    top.plot(ov["time_us"], ov["nm"], "r", lw=2.2, label="reduced equations (fit)")
    top.plot(ov["time_us"], -np.asarray(ov["nm"]), "r", lw=2.2)
    top.set_ylabel("w (nm)")
    top.set_title(f"(c) δ′ = {key.split('/')[0]} from mode 1: R* = {report['R_star_nm'][key]:.4f} "
                  f"nm ({report['end_state'][key]})", fontsize=10)
    top.legend(fontsize=7, loc="lower right", ncol=4)
    for k, (a, b) in enumerate([(t[0], t[0] + 1.0), (t[-1] - 1.0, t[-1])]):
        ax = fig.add_subplot(2, 2, 3 + k)
        sel = (t >= a) & (t <= b)
        for j, w in enumerate(run.w_nm):
            ax.plot(t[sel], w[sel], color=color(j), lw=1)
        ax.set_xlabel("t (µs)")
        ax.set_ylabel("w (nm)")
        ax.set_title("early" if k == 0 else "late", fontsize=9)
    fig.tight_layout()
    return save(fig, path)


def plot_comsol_d(report: dict, path) -> Path:
    """Fig. comsol(d): the δ′ = 0.2 traces from both starts, the predictions as lines."""
    plt = pyplot()
    keys = report["run_keys"]["predicted"]
    fig, axes = plt.subplots(len(keys), 1, figsize=(10, 6), sharex=True)
    preds = report[report["predicted_key"]]
    styles = {"paper_rule": ("r", 3.0), "paper_rule_windowed": ("m", 1.5), "modal": ("k", 1.5),
              "extended": ("c", 1.5)}
    for ax, key in zip(axes, keys):
        run = read_run(report["files"]["runs"][key])
        _traces(ax, run, 0.3)
        for name, value in preds.items():
            if value is None:          # a predictor without an answer (predictors_missing)
                continue
            color, lw = styles.get(name, ("gray", 1.0))
            ax.axhline(value, color=color, lw=lw, label=f"predicted: {name} {value:.4f} nm")
            ax.axhline(-value, color=color, lw=lw)
        start = "mode 1 (the paper's start)" if key.endswith("mode1") else "the ccw chiral mode"
        ax.set_title(f"(d) δ′ = {key.split('/')[0]} from {start}: {report['end_state'][key]}, "
                     f"R* = {report['R_star_nm'][key]:.4f} nm", fontsize=10)
        ax.set_ylabel("w (nm)")
        ax.legend(fontsize=7, loc="lower right", ncol=2)
    axes[-1].set_xlabel("t (µs)")
    fig.tight_layout()
    return save(fig, path)
