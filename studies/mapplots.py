"""Files of ``chiral-plates map``: MAP.csv (the curves, one row per point) and MAP.png
(regions shaded by their stable states, the curves, the samples and the paper's points)."""
from __future__ import annotations

import csv

import numpy as np

from runfiles import atomic_write

from .figures.common import pyplot, save

CURVE_STYLE = {"threshold": ("k", "-"), "non_chiral_fold": ("tab:blue", "-"),
               "loop_upper_fold": ("tab:red", "-"), "loop_lower_fold": ("tab:red", "--")}


def write_map_csv(path, curves: dict, x: str, y: str):
    """One row per curve point: ``curve``, x, y (named by the map's parameters)."""
    def write(tmp):
        with open(tmp, "w", newline="") as fh:
            out = csv.writer(fh)
            out.writerow(["curve", x.replace("-", "_"), y.replace("-", "_")])
            for name, c in curves.items():
                for px, py in c["points"]:
                    out.writerow([name, f"{px:.10g}", f"{py:.10g}"])
    return atomic_write(path, write)


def plot_map(path, grid: dict, curves: dict, samples, marks, x: str, y: str, title: str):
    """Regions (a colour per label, named in the legend), the curves, the sample points
    (filled: their transients agree with the label; a cross: they do not; open: none
    settled) and the marked points (stars)."""
    plt = pyplot()
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    fig, ax = plt.subplots(figsize=(8, 5.5))
    colours = plt.get_cmap("Pastel1").colors
    n = len(grid["labels"])
    cmap = ListedColormap([colours[k % len(colours)] for k in range(n)])
    ax.pcolormesh(grid["x"], grid["y"], grid["index"], cmap=cmap, vmin=-0.5, vmax=n - 0.5,
                  shading="nearest")
    handles = [Patch(color=colours[k % len(colours)], label=" + ".join(lab))
               for k, lab in enumerate(grid["labels"])]
    for name, c in curves.items():
        pts = np.asarray(c["points"])
        colour, ls = CURVE_STYLE.get(name, ("tab:purple", ":") if name.startswith("torus")
                                     else ("tab:green", "-."))
        (line,) = ax.plot(pts[:, 0], pts[:, 1], color=colour, ls=ls, lw=1.6,
                          label=name.replace("_", " "))
        handles.append(line)
    for s in samples:
        style = {True: dict(marker="o", mfc="k"), False: dict(marker="x", mfc="none"),
                 None: dict(marker="o", mfc="none")}[s["agrees"]]
        ax.plot(s["x"], s["y"], color="k", ms=6, ls="none", **style)
    handles.append(ax.plot([], [], "ko", ms=6, label="transients agree")[0])
    for mx, my in marks:
        ax.plot(mx, my, marker="*", color="gold", mec="k", ms=14, ls="none")
    if marks:
        handles.append(ax.plot([], [], marker="*", color="gold", mec="k", ms=12, ls="none",
                               label="the paper's points")[0])
    names = {"delta-prime": "δ′", "q-factor": "Q", "detuning": "Γ/2ω1"}
    ax.set_xlabel(names.get(x, x))
    ax.set_ylabel(names.get(y, y))
    ax.set_xlim(grid["x"][0], grid["x"][-1])
    ax.set_ylim(grid["y"][0], grid["y"][-1])
    ax.legend(handles=handles, fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return save(fig, path)
