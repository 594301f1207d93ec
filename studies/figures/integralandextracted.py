"""Fig. integralandextracted: amplitude-oscillation periods of undamped trimers, the
quadrature formula (eq:periodclosed/eq:periodopen) against periods extracted from full
trajectories (envelope, Butterworth filter, smallest spacing of maxima; app:methods)."""
import numpy as np

from reduced import conserved as cq
from reduced.ensemble import integrate_ensemble, uniform_times
from reduced.model import TrimerParams, chiral_state

from .common import pyplot, save

SETS = [(1.0, 0.1, "tab:purple"), (2.0, 0.1, "tab:brown"), (1.0, 0.6, "tab:pink"),
        (2.0, 0.6, "tab:gray")]


def _curve(p, r0s):
    return np.array([cq.period_quadrature(cq.conserved_quantity(r, np.pi / 2, p), p) for r in r0s])


def compute(quick: bool = False) -> dict:
    """The figure's data (``quick``: fewer points, shorter runs)."""
    out = []
    n_pts = 6 if quick else 12
    for k, delta, color in SETS:
        p = TrimerParams(epsilon=0.0, delta=delta, k=k)
        r_sep = np.sqrt(4 * delta / 3)           # separatrix crossing at c = π/2
        r_line = np.linspace(0.02, 1.8, 400) * r_sep
        r_pts = np.concatenate([np.linspace(0.15, 0.85, n_pts // 2),
                                np.linspace(1.15, 1.7, n_pts - n_pts // 2)]) * r_sep
        predicted = _curve(p, r_pts)
        t_end = float(min(4.5 * predicted.max(), 20000.0))
        t = uniform_times(0.0, t_end, 0.1)
        y0 = np.array([chiral_state(r, np.pi / 2, p) for r in r_pts])
        res = integrate_ensemble(y0, p, (0.0, t_end), t, rtol=1e-7, atol=1e-10)
        # low-pass well above the amplitude oscillation, well below the fast frequency ω
        cutoffs = np.minimum(0.5 * p.omega, 4 * 2 * np.pi / predicted)
        extracted = np.array([cq.extracted_period(t, res.y[i, 0], cutoffs[i])
                              for i in range(len(r_pts))])
        out.append({"k": k, "delta": delta, "color": color, "r_line": r_line,
                    "T_line": _curve(p, r_line), "r_points": r_pts, "T_extracted": extracted,
                    "T_predicted": predicted, "r_sep": r_sep})
    return {"sets": out}


def plot(data: dict, path):
    """Draw ``data`` into the PNG ``path``; returns the path."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for s in data["sets"]:
        lab = f"k = {s['k']:g}, δ = {s['delta']:g}"
        ax.plot(s["r_line"] / s["r_sep"], s["T_line"], color=s["color"], label=lab)
        ax.plot(s["r_points"] / s["r_sep"], s["T_extracted"], "o", color=s["color"], ms=4)
    ax.axvline(1.0, color="k", ls=":", lw=0.8)
    ax.set_yscale("log")
    ax.set_xlabel("r(0) / r_separatrix  (c(0) = π/2)")
    ax.set_ylabel("period T")
    ax.set_title("Undamped periods: quadrature (lines) vs full trajectories (dots)", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return save(fig, path)
