"""Fig. baselinespectra: Floquet multipliers |ρ| vs ε, δ, k and γ around the baseline.

Vertical lines: where eq:trimerfp (eq:fixedamp for γ) predicts that amplification ends.
"""
import numpy as np

from reduced.averaging import gamma_window
from reduced.floquet import floquet
from reduced.model import TrimerParams

from .common import pyplot, save

BASE = TrimerParams(epsilon=0.01, delta=0.1, k=1.0)


def compute(quick: bool = False) -> dict:
    """The figure's data (``quick``: fewer points, shorter runs)."""
    n = 12 if quick else 41
    sweeps = {
        "epsilon": (np.linspace(0.0, 0.04, n), lambda v: BASE.with_(epsilon=v)),
        "delta": (np.linspace(0.0, 0.3, n), lambda v: BASE.with_(delta=v)),
        "k": (np.linspace(0.0, 2.0, n), lambda v: BASE.with_(k=v)),
        "gamma": (np.linspace(3.9, 4.1, n), lambda v: BASE.with_(gamma=v)),
    }
    out = {}
    w = BASE.omega
    bounds = {"epsilon": [BASE.delta / (2 * w)], "delta": [2 * w * BASE.epsilon],
              "k": [TrimerParams.coupling_for(BASE.delta / (2 * BASE.epsilon))],
              "gamma": list(gamma_window(BASE))}
    for name, (values, make) in sweeps.items():
        rho = np.array([np.sort(np.abs(floquet(make(v)).multipliers))[::-1] for v in values])
        out[name] = {"values": values, "abs_rho": rho, "threshold": bounds[name]}
    return out


def plot(data: dict, path):
    """Draw ``data`` into the PNG ``path``; returns the path."""
    plt = pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(9, 6.5))
    labels = {"epsilon": "damping ε", "delta": "modulation δ", "k": "coupling k (γ = 2√(1+3k))",
              "gamma": "modulation frequency γ"}
    for ax, (name, d) in zip(axes.ravel(), data.items()):
        ax.plot(d["values"], d["abs_rho"][:, 0], color="tab:brown", label="amplified")
        ax.plot(d["values"], d["abs_rho"][:, -1], color="tab:blue", label="attenuated")
        ax.plot(d["values"], d["abs_rho"][:, 1:-1], color="tab:purple", lw=0.8)
        ax.axhline(1, color="k", lw=0.8)
        for x in d["threshold"]:
            if d["values"][0] <= x <= d["values"][-1]:
                ax.axvline(x, color="tab:red", ls="--", lw=1, label="eq:trimerfp threshold")
        ax.set_xlabel(labels[name])
        ax.set_ylabel("|ρ|")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("Floquet spectra of the trimer (baseline ε = 0.01, δ = 0.1, k = 1, γ = 2ω)")
    fig.tight_layout()
    return save(fig, path)
