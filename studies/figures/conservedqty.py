"""Fig. conservedqty: level curves of C (eq:conserved) and full undamped trajectories
against the reduced amplitude (ε = 0, δ = 0.6, k = 1, γ = 4)."""
import numpy as np

from reduced import averaging as av
from reduced import conserved as cq
from reduced.ensemble import integrate_ensemble, uniform_times
from reduced.model import TrimerParams, chiral_state

from .common import pyplot, save

PARAMS = TrimerParams(epsilon=0.0, delta=0.6, k=1.0)


def compute(quick: bool = False) -> dict:
    """The figure's data (``quick``: fewer points, shorter runs)."""
    p = PARAMS
    r_star = np.sqrt(2 * p.delta / 3)
    r0s = r_star * np.array([0.3, 0.7, 1.0, 1.3, 1.75])
    c = np.linspace(0, np.pi, 721)
    curves = []
    for r0 in r0s:
        C = cq.conserved_quantity(r0, np.pi / 2, p)
        curves.append((C, cq.level_curve(C, c, p, +1), cq.level_curve(C, c, p, -1)))
    t_end = 150.0 if quick else 300.0
    t = uniform_times(0.0, t_end, 0.02)
    y0 = np.array([chiral_state(r0, np.pi / 2, p) for r0 in r0s])
    res = integrate_ensemble(y0, p, (0, t_end), t, rtol=1e-7, atol=1e-10)
    reduced = [2 * np.abs(av.integrate_reduced(p, 0.5 * r0 * np.exp(0.5j * np.pi), t)) for r0 in r0s]
    return {"c": c, "curves": curves, "separatrix": cq.separatrix(c, p), "r0": r0s, "t": t,
            "x": res.y[:, :3], "reduced": np.array(reduced), "r_star": r_star}


def plot(data: dict, path):
    """Draw ``data`` into the PNG ``path``; returns the path."""
    plt = pyplot()
    fig = plt.figure(figsize=(10, 6))
    ax = fig.add_subplot(1, 2, 1)
    colors = plt.cm.viridis(np.linspace(0, 0.9, len(data["r0"])))
    for (C, up, lo), col in zip(data["curves"], colors):
        ax.plot(data["c"], up, color=col)
        ax.plot(data["c"], lo, color=col)
    ax.plot(data["c"], data["separatrix"], "--", color="tab:pink", label="separatrix (C = 0)")
    ax.plot([np.pi / 4, 3 * np.pi / 4], [0, 0], "--", color="tab:pink")
    ax.plot([np.pi / 4, 3 * np.pi / 4], [0, 0], "o", color="tab:pink")
    ax.plot(np.pi / 2, data["r_star"], "k*", ms=10, label="(r*, c*)")
    ax.set_xlabel("phase offset c")
    ax.set_ylabel("amplitude r")
    ax.legend(fontsize=7)
    ax.set_title("(a) level curves of C", fontsize=9)
    n = len(data["r0"])
    for i in range(n):
        a = fig.add_subplot(n, 2, 2 * (n - i))
        for j in range(3):
            a.plot(data["t"], data["x"][i, j], lw=0.3, color=colors[i], alpha=0.6)
        a.plot(data["t"], data["reduced"][i], color=colors[i], lw=2)
        a.set_ylim(-1.1, 1.1)
        a.set_yticks([])
        a.text(0.01, 0.8, f"r(0) = {data['r0'][i] / data['r_star']:.2f} r*", transform=a.transAxes,
               fontsize=7)
        if i == 0:
            a.set_xlabel("t")
        else:
            a.set_xticks([])
    fig.suptitle("(b) full trajectories (thin) and reduced amplitude (thick), ε = 0, δ = 0.6, k = 1")
    fig.tight_layout()
    return save(fig, path)
