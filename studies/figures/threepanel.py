"""Fig. threepanel: a full trajectory from the amplified Floquet mode, with the reduced
equation, the linear growth e^{gt}, t_NL and the linearised ringdown (ε = 0.06, δ = 0.6, k = 1)."""
import numpy as np
from scipy.signal import find_peaks

from reduced import averaging as av
from reduced.model import TrimerParams, complex_amplitudes
from reduced.trajectory import trajectory

from .common import pyplot, save

PARAMS = TrimerParams(epsilon=0.06, delta=0.6, k=1.0)


def compute(quick: bool = False) -> dict:
    """The figure's data (``quick``: fewer points, shorter runs)."""
    p = PARAMS
    tr = trajectory(p, t_end=250.0, dt=0.02, window=40.0)
    a0 = complex_amplitudes(0.0, tr.y[:, 0], p.omega)[0]
    reduced = 2 * np.abs(av.integrate_reduced(p, a0, tr.t))
    r_star = av.fixed_point_amplitude(p)
    g = av.growth_rate(p)
    r0 = 2 * abs(a0)
    i_peak = find_peaks(reduced)[0][0]
    t_p, r_p = tr.t[i_peak], reduced[i_peak]
    tt = tr.t[i_peak:]
    ringdown = r_star + (r_p - r_star) * np.exp(-p.epsilon * (tt - t_p) / 2) * np.cos(
        av.ringdown_damped_frequency(p) * (tt - t_p))
    return {"t": tr.t, "x": tr.y[:3], "reduced": reduced, "r_star": r_star, "growth": r0 * np.exp(g * tr.t),
            "t_nl": av.nonlinear_time(p, r0), "ringdown_t": tt, "ringdown": ringdown,
            "steady_amplitude": tr.steady_amplitude, "phase_steps": tr.phase_steps}


def plot(data: dict, path):
    """Draw ``data`` into the PNG ``path``; returns the path."""
    plt = pyplot()
    fig = plt.figure(figsize=(9, 6.5))
    top = fig.add_subplot(2, 1, 1)
    t, x = data["t"], data["x"]
    colors = ["tab:blue", "tab:green", "tab:orange"]
    for j in range(3):
        top.plot(t, x[j], color=colors[j], lw=0.4)
    top.plot(t, data["reduced"], color="tab:red", lw=2, label="reduced equation |2A|")
    sel = data["growth"] < 1.2 * data["reduced"].max()
    top.plot(t[sel], data["growth"][sel], color="tab:purple", lw=1.5, label="r(0) e^{gt}")
    top.plot(data["ringdown_t"], data["ringdown"], "c--", lw=1.5, label="linearised ringdown")
    top.axvline(data["t_nl"], color="k", ls=":", label="t_NL")
    top.axhline(data["r_star"], color="gray", lw=0.8)
    top.set_xlabel("t")
    top.set_ylabel("x_j")
    top.legend(fontsize=7, loc="lower right")
    top.set_title("Full trimer from the amplified Floquet mode (ε = 0.06, δ = 0.6, k = 1, γ = 4)")
    for pos, (t0, t1, label) in zip((3, 4), ((0, 30, "initial growth"), (210, 240, "steady state"))):
        ax = fig.add_subplot(2, 2, pos)
        m = (t >= t0) & (t <= t1)
        for j in range(3):
            ax.plot(t[m], x[j][m], color=colors[j], label=f"x_{j}")
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("t")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return save(fig, path)
