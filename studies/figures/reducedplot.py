"""Fig. reducedplot: rescaled steady amplitude r*/√δ vs ω_rs = 2ωε/δ collapses onto
√(2/3)(1 − ω_rs²)^{1/4}; k varied for each (δ, ε); t = 2000, last 200."""
import numpy as np

from reduced.model import TrimerParams
from reduced.trajectory import sweep_steady_amplitudes

from .common import pyplot, save

COMBOS = [("δ", 0.3, 0.06), ("δ", 0.6, 0.06), ("δ", 0.9, 0.06), ("ε", 0.6, 0.03), ("ε", 0.6, 0.09)]


def compute(quick: bool = False) -> dict:
    """The figure's data (``quick``: fewer points, shorter runs)."""
    n = 5 if quick else 10
    out = []
    for label, delta, eps in COMBOS:
        # ω_rs = 2ωε/δ from 0.1 to 0.95 by choosing ω (hence k)
        w_rs = np.linspace(0.1, 0.95, n)
        omega = w_rs * delta / (2 * eps)
        keep = omega >= 1.1   # k ≳ 0.07: a coupled trimer (k = 0 has no chiral selection)
        plist = [TrimerParams.from_omega(w, epsilon=eps, delta=delta) for w in omega[keep]]
        amp, _ = sweep_steady_amplitudes(plist, t_end=2000.0, window=200.0)
        out.append({"label": f"δ = {delta:g}, ε = {eps:g} (varied {label})", "w_rs": w_rs[keep],
                    "r_rs": amp.mean(axis=1) / np.sqrt(delta)})
    x = np.linspace(0, 1, 400)
    return {"sets": out, "x": x, "curve": np.sqrt(2 / 3) * (1 - x ** 2) ** 0.25}


def plot(data: dict, path):
    """Draw ``data`` into the PNG ``path``; returns the path."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    ax.plot(data["x"], data["curve"], color="k", lw=2, label="√(2/3)(1 − ω_rs²)^{1/4}")
    for s, m in zip(data["sets"], "osD^v"):
        ax.plot(s["w_rs"], s["r_rs"], m, ms=5, ls="none", label=s["label"])
    ax.set_xlabel("ω_rs = 2ωε/δ")
    ax.set_ylabel("r_rs = r / √δ")
    ax.legend(fontsize=7)
    ax.set_title("Universal rescaled steady amplitude", fontsize=10)
    fig.tight_layout()
    return save(fig, path)
