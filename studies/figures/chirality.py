"""Fig. chirality: Δφ_max of the steady state vs k, ε, δ, γ, the initial norm |y0|, and a
histogram over random initial directions (app:chirality)."""
import numpy as np

from dynamics.readouts import delta_phi_max
from reduced.chirality import chirality_parameter
from reduced.ensemble import integrate_ensemble, uniform_times
from reduced.model import TrimerParams
from reduced.trajectory import sweep_steady_amplitudes
from reduced.floquet import amplified_mode

from .common import pyplot, save

BASE = TrimerParams(epsilon=0.01, delta=0.1, k=1.0)


def _dphi_from(y0, params, t_end):
    t = uniform_times(t_end - 50.0, t_end, 0.05)  # the last 1000 samples
    res = integrate_ensemble(y0, params, (0.0, t_end), t)
    return np.array([delta_phi_max(chirality_parameter(t, res.y[i], params.omega))
                     for i in range(len(y0))])


def compute(quick: bool = False) -> dict:
    """The figure's data (``quick``: fewer points, shorter runs)."""
    n = 6 if quick else 15
    long, short = (3000.0, 2000.0) if quick else (10000.0, 2000.0)
    sweeps = {
        "k": (np.linspace(0.3, 2.0, n), lambda v: BASE.with_(k=v), long),
        "epsilon": (np.linspace(0.0025, 0.02, n), lambda v: BASE.with_(epsilon=v), long),
        "delta": (np.linspace(0.06, 0.3, n), lambda v: BASE.with_(delta=v), short),
        "gamma": (np.linspace(3.98, 4.06, n), lambda v: BASE.with_(gamma=v), short),
    }
    out = {}
    for name, (values, make, t_end) in sweeps.items():
        _, dphi = sweep_steady_amplitudes([make(v) for v in values], t_end=t_end, window=50.0)
        out[name] = {"values": values, "delta_phi_max": dphi}
    norms = np.geomspace(1e-3, 0.5, n)
    mode = amplified_mode(BASE, 1.0)
    out["norm"] = {"values": norms, "delta_phi_max": _dphi_from(norms[:, None] * mode, BASE, short)}
    rng = np.random.default_rng(0)
    d = rng.standard_normal((200 if quick else 2000, 6))
    y0 = 0.1 * d / np.linalg.norm(d, axis=1, keepdims=True)
    out["random"] = {"delta_phi_max": _dphi_from(y0, BASE, long)}
    out["gamma_threshold"] = 2 * BASE.omega - np.sqrt(BASE.delta ** 2 - (2 * BASE.omega * BASE.epsilon) ** 2) / (2 * BASE.omega)
    return out


def plot(data: dict, path):
    """Draw ``data`` into the PNG ``path``; returns the path."""
    plt = pyplot()
    fig, axes = plt.subplots(3, 2, figsize=(9, 8.5))
    labels = {"k": "k", "epsilon": "ε", "delta": "δ", "gamma": "γ", "norm": "|y0| (Floquet mode)"}
    for ax, name in zip(axes.ravel(), labels):
        d = data[name]
        ax.semilogy(d["values"], np.maximum(d["delta_phi_max"], 1e-12), "o-", ms=4)
        ax.set_xlabel(labels[name])
        ax.set_ylabel("Δφ_max (rad)")
        if name == "norm":
            ax.set_xscale("log")
        if name == "gamma":
            ax.axvline(data["gamma_threshold"], color="tab:red")
    ax = axes[2, 1]
    v = np.maximum(data["random"]["delta_phi_max"], 1e-12)
    ax.hist(np.log10(v), bins=40)
    ax.set_xlabel("log10 Δφ_max, random directions, |y0| = 0.1")
    ax.set_ylabel("count")
    fig.suptitle("Deviation from 2π/3 phase spacing in the steady state (baseline ε = 0.01, δ = 0.1, k = 1)")
    fig.tight_layout()
    return save(fig, path)
