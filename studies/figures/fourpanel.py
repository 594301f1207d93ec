"""Fig. 4panel: steady amplitude of the full trimer vs ε, δ, k and γ (others at baseline),
against eq:fixedamp; t = 10000, amplitude = max over the last 200 (app:methods)."""
import numpy as np

from reduced import averaging as av
from reduced.ensemble import integrate_ensemble, uniform_times
from reduced.model import TrimerParams, chiral_state
from reduced.trajectory import sweep_steady_amplitudes

from .common import ANALYTIC, NUMERIC, pyplot, save

BASE = TrimerParams(epsilon=0.01, delta=0.1, k=1.0)


def sweeps(n: int):
    """The four parameter sweeps of the figure (values and parameter makers)."""
    return {
        "epsilon": (np.linspace(0.0025, 0.024, n), lambda v: BASE.with_(epsilon=v)),
        "delta": (np.linspace(0.045, 0.3, n), lambda v: BASE.with_(delta=v)),
        "k": (np.linspace(0.2, 2.0, n), lambda v: BASE.with_(k=v)),
        "gamma": (np.linspace(3.97, 4.08, n), lambda v: BASE.with_(gamma=v)),
    }


def compute(quick: bool = False, t_end: float | None = None) -> dict:
    """The figure's data (``quick``: fewer points, shorter runs)."""
    n = 6 if quick else 16
    t_end = t_end or (3000.0 if quick else 10000.0)
    out = {}
    for name, (values, make) in sweeps(n).items():
        plist = [make(v) for v in values]
        amp, dphi = sweep_steady_amplitudes(plist, t_end=t_end, window=200.0)
        fine = np.linspace(values[0], values[-1], 300)
        theory = np.array([av.fixed_point_amplitude(make(v)) for v in fine])
        out[name] = {"values": values, "amplitude": amp, "theory_x": fine, "theory": theory,
                     "r_star": np.array([av.fixed_point_amplitude(q) for q in plist]),
                     "delta_phi_max": dphi}
    out["gamma_min"] = av.gamma_min(BASE)
    # Off resonance the Floquet start (norm 0.1) decays once γ leaves the Floquet window
    # and r̃* exceeds it; a start on the ansatz at 0.9 r* shows the branch itself.
    g = out["gamma"]
    plist = [BASE.with_(gamma=v) for v in g["values"]]
    y0 = np.array([chiral_state(0.9 * av.fixed_point_amplitude(q), av.fixed_point_phase(q), q)
                   if np.isfinite(av.fixed_point_amplitude(q)) else np.full(6, 0.1) for q in plist])
    t = uniform_times(t_end - 200.0, t_end, 0.05)
    res = integrate_ensemble(y0, plist, (0.0, t_end), t)
    g["amplitude_from_ansatz"] = res.y[:, :3].max(axis=2)
    return out


def plot(data: dict, path):
    """Draw ``data`` into the PNG ``path``; returns the path."""
    plt = pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(9, 6.5))
    labels = {"epsilon": "ε", "delta": "δ", "k": "k (γ = 2√(1+3k))", "gamma": "γ"}
    base = {"epsilon": BASE.epsilon, "delta": BASE.delta, "k": BASE.k, "gamma": 2 * BASE.omega}
    for ax, name in zip(axes.ravel(), labels):
        d = data[name]
        ax.plot(d["theory_x"], d["theory"], **ANALYTIC)
        ax.plot(d["values"], d["amplitude"].mean(axis=1), **NUMERIC)
        if "amplitude_from_ansatz" in d:
            ax.plot(d["values"], d["amplitude_from_ansatz"].mean(axis=1), "s", mfc="none",
                    color="tab:green", ms=6, label="full trimer, started at 0.9 r*")
        ax.axvline(base[name], color="tab:blue", lw=0.8)
        if name == "gamma":
            ax.axvline(data["gamma_min"], color="tab:red", ls="--", lw=0.8, label="γ_min (eq:minshift)")
        ax.set_xlabel(labels[name])
        ax.set_ylabel("steady amplitude")
    axes[0, 0].legend(fontsize=7)
    axes[1, 1].legend(fontsize=7)
    fig.suptitle("Steady amplitudes: full trimer vs eq:fixedamp (baseline ε = 0.01, δ = 0.1, k = 1)")
    fig.tight_layout()
    return save(fig, path)
