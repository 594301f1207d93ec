"""Fig. responselimit: stable and unstable steady amplitudes (eq:fixedampalpha,
eq:unstablefixedampalpha) collapse onto γ± as α → 0, the edges of the Floquet window."""
import numpy as np

from reduced import averaging as av
from reduced.floquet import floquet
from reduced.model import TrimerParams

from .common import pyplot, save

BASE = TrimerParams(epsilon=0.01, delta=0.1, k=1.0)


def compute(quick: bool = False) -> dict:
    """The figure's data (``quick``: fewer points, shorter runs)."""
    gam = np.linspace(3.9, 4.2, 120 if quick else 400)
    alphas = [1.0, 0.1, 0.01, 0.001]
    curves = []
    for a in alphas:
        stable = np.array([av.fixed_point_amplitude(BASE.with_(gamma=g, alpha=a)) for g in gam])
        unstable = np.array([av.unstable_fixed_point_amplitude(BASE.with_(gamma=g, alpha=a))
                             for g in gam])
        curves.append({"alpha": a, "stable": stable, "unstable": unstable})
    g_f = np.linspace(3.9, 4.1, 30 if quick else 100)
    rho = np.array([np.abs(floquet(BASE.with_(gamma=g)).multipliers) for g in g_f])
    return {"gamma": gam, "curves": curves, "gamma_floquet": g_f, "abs_rho": rho,
            "window": av.gamma_window(BASE)}


def plot(data: dict, path):
    """Draw ``data`` into the PNG ``path``; returns the path."""
    plt = pyplot()
    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
    colors = plt.cm.plasma(np.linspace(0, 0.8, len(data["curves"])))
    for c, col in zip(data["curves"], colors):
        a.plot(data["gamma"], c["stable"], color=col, label=f"α = {c['alpha']:g}")
        a.plot(data["gamma"], c["unstable"], "--", color=col)
    a.set_yscale("log")
    a.set_ylabel("r* (solid), r̃* (dashed)")
    a.legend(fontsize=7)
    b.plot(data["gamma_floquet"], data["abs_rho"], color="tab:purple", lw=0.8)
    b.axhline(1, color="k", lw=0.8)
    for g in data["window"]:
        a.axvline(g, color="k", ls="--", lw=0.8)
        b.axvline(g, color="k", ls="--", lw=0.8)
    b.set_xlabel("γ")
    b.set_ylabel("|ρ|")
    a.set_title("α → 0: the nonlinear response tends to the Floquet window [γ−, γ+]", fontsize=10)
    fig.tight_layout()
    return save(fig, path)
