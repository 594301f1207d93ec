"""Fig. basin_radius: p_basin vs k (δ = 0.6, ε = 0.06, γ = 2ω) by the binary search of
app:basin, with the search history for two k values."""
import numpy as np

from reduced.basin import BasinSettings, basin_radius
from reduced.model import TrimerParams

from .common import pyplot, save


def compute(quick: bool = False, progress=None) -> dict:
    """The figure's data (``quick``: fewer points, shorter runs)."""
    ks = np.round(np.arange(0.1, 2.0001, 0.1 if not quick else 0.475), 4)
    settings = BasinSettings(n_points=30 if quick else 300)
    rows = []
    for k in ks:
        res = basin_radius(TrimerParams(epsilon=0.06, delta=0.6, k=float(k)), settings)
        rows.append(res)
        if progress:
            progress(float(k), res.p_basin)
    return {"k": ks, "p_basin": np.array([r.p_basin for r in rows]),
            "history": [r.evaluations for r in rows], "n_points": settings.n_points}


def plot(data: dict, path):
    """Draw ``data`` into the PNG ``path``; returns the path."""
    plt = pyplot()
    fig = plt.figure(figsize=(8, 6))
    top = fig.add_subplot(2, 1, 1)
    top.plot(data["k"], data["p_basin"], "o-", color="tab:blue")
    top.set_xlabel("coupling k")
    top.set_ylabel("p_basin")
    top.set_title(f"Basin radius of the chiral steady amplitude ({data['n_points']} points per sphere)",
                  fontsize=10)
    picks = [len(data["k"]) // 4, (3 * len(data["k"])) // 4]
    for pos, i in zip((3, 4), picks):
        ax = fig.add_subplot(2, 2, pos)
        hist = data["history"][i]
        ps = [p for p, _ in hist]
        ax.plot(range(1, len(ps) + 1), ps, "k-", lw=0.8)
        for n, (p, f) in enumerate(hist, 1):
            ax.plot(n, p, "o", color="tab:green" if f == 0 else "tab:red")
        ax.axhline(data["p_basin"][i], color="tab:blue", ls="--")
        ax.set_xlabel("search step")
        ax.set_ylabel("p")
        ax.set_title(f"k = {data['k'][i]:g} (green: all converge)", fontsize=9)
        top.plot(data["k"][i], data["p_basin"][i], "s", mfc="none", mec="k", ms=10)
    fig.tight_layout()
    return save(fig, path)
