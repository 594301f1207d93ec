"""Fig. piover3: small-k fixed points near π/3 phase spacing: first-order perturbation
theory (app:perturb) against full trajectories (ε = 0.01, δ = 0.1, γ = 2√(1+3k), t = 5000)."""
import numpy as np

from reduced.conserved import separatrix
from reduced.ensemble import integrate_ensemble, uniform_times
from reduced.model import TrimerParams, complex_amplitudes
from reduced.perturb import perturbative_fixed_point

from .common import pyplot, save

DELTA, EPS = 0.1, 0.01


def compute(quick: bool = False) -> dict:
    """The figure's data (``quick``: fewer points, shorter runs)."""
    ks = (np.concatenate([np.linspace(0.0, 0.05, 6), np.linspace(0.1, 0.4, 4)]) if quick else
          np.concatenate([np.linspace(0.0, 0.05, 21), np.linspace(0.06, 0.4, 18)]))
    t_end = 5000.0
    t = uniform_times(t_end - 100.0, t_end, 0.05)
    plist = [TrimerParams(epsilon=EPS, delta=DELTA, k=float(k)) for k in ks]
    # start each run at the perturbative fixed point of the ansatz eq:smallkansatz (beyond
    # the branch's end, k ≈ 0.03, at the last point it still gives)
    y0 = []
    for p in plist:
        r, phi = perturbative_fixed_point(min(p.k, 0.03), DELTA, EPS)
        a = 0.5 * r * np.exp(1j * phi)
        y0.append(np.concatenate([2 * a.real, -2 * p.omega * a.imag]))
    res = integrate_ensemble(np.array(y0), plist, (0.0, t_end), t)
    amp = res.y[:, :3].max(axis=2)
    phase = np.array([np.angle(np.mean(complex_amplitudes(t, res.y[i], p.omega), axis=1))
                      for i, p in enumerate(plist)])
    pert_r, pert_phi = zip(*(perturbative_fixed_point(k, DELTA, EPS) for k in ks))
    pert_r, pert_phi = np.array(pert_r), np.array(pert_phi)
    # distance of each oscillator's amplitude from the separatrix at its phase (single
    # oscillator, ω = 1): r_sep(c) with c the phase relative to the modulation
    offsets = 2 * np.pi * np.arange(3) / 3
    single = TrimerParams(epsilon=0.0, delta=DELTA, k=0.0)

    def sep(phi):
        return separatrix(np.mod((phi - offsets / 2), np.pi), single)
    return {"k": ks, "amp": amp, "phase": phase, "pert_r": pert_r, "pert_phi": pert_phi,
            "amp_minus_sep": amp - sep(phase), "pert_minus_sep": pert_r - sep(pert_phi),
            "chiral_r": np.array([np.sqrt(2 / 3) * (DELTA ** 2 - (2 * p.omega * EPS) ** 2) ** 0.25
                                  for p in plist])}


def plot(data: dict, path):
    """Draw ``data`` into the PNG ``path``; returns the path."""
    plt = pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(7, 9), sharex=True)
    pert = data["k"] <= 0.06  # first order in k: drawn where it can hold
    colors = ["tab:blue", "tab:green", "tab:orange"]
    k = data["k"]
    for j in range(3):
        axes[0].plot(k, data["amp"][:, j], "o-", ms=3, color=colors[j], label=f"x_{j} numerics")
        axes[0].plot(k[pert], data["pert_r"][pert, j], "--", color=colors[j])
        axes[1].plot(k, np.mod(data["phase"][:, j], np.pi / 3), "o", ms=3, color=colors[j])
        axes[1].plot(k[pert], np.mod(data["pert_phi"][pert, j], np.pi / 3), "--", color=colors[j])
        axes[2].plot(k, data["amp_minus_sep"][:, j], "o", ms=3, color=colors[j])
        axes[2].plot(k[pert], data["pert_minus_sep"][pert, j], "--", color=colors[j])
    axes[0].plot(k, data["chiral_r"], color="tab:red", label="2π/3 fixed point (eq:trimerfp)")
    axes[0].set_ylabel("amplitude r_j")
    axes[0].legend(fontsize=7)
    axes[1].set_ylabel("phase φ_j mod π/3")
    axes[2].set_ylabel("r_j − r_separatrix")
    axes[2].axhline(0, color="k", lw=0.8)
    axes[2].set_xlabel("k (γ = 2√(1+3k))")
    axes[0].set_title("Small-k fixed points: perturbation theory (dashed) vs numerics", fontsize=10)
    fig.tight_layout()
    return save(fig, path)
