"""Picture of a fit: traces, envelope, windows, both fits and the reduced-equation overlay."""
from __future__ import annotations

from pathlib import Path


from runfiles import atomic_write
from .fit import FitResult
from .traces import CentroidTraces


def plot_fit(result: FitResult, traces: CentroidTraces, path) -> Path:
    """PNG of the traces, amplitude trace, windows and both fits' reduced-equation overlays."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    r = result.R_star_nm
    t = traces.time_us
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(10, 7), gridspec_kw={"height_ratios": [2, 1]})
    colors = ["tab:blue", "tab:green", "tab:orange"]
    for j in range(len(traces.w_nm)):
        ax.plot(t, traces.w_nm[j], color=colors[j % len(colors)], lw=0.3, label=f"w{j} (region {j})")
    ax.plot(result.envelope_time_us, result.envelope_nm, "k", lw=1.5, label="amplitude trace")
    ax.plot(result.overlay_time_us, result.overlay_nm, "r", lw=2,
            label="reduced equation (global-fit parameters)")
    shade = {"growth": "tab:purple", "ringdown": "tab:cyan", "converged": "tab:gray"}
    for name, (a, b) in result.windows_us.to_dict().items():
        ax.axvspan(a, b, color=shade[name], alpha=0.12, label=f"{name} window")
    ax.axhline(r, color="k", ls=":", lw=0.8)
    ax.set_ylabel("w (nm)")
    ax.legend(fontsize=7, ncol=2, loc="lower right")
    ax.set_title(f"Fit of the discrete trimer to {Path(result.source).name or 'traces'}: "
                 f"R* = {r:.4g} nm, ω = ω1/ω0 = {result.omega:.6f}", fontsize=10)
    # lower panel: the amplitude trace against the reduced equation with either parameter set
    bx.plot(result.envelope_time_us, result.envelope_nm, "k", lw=1.5, label="amplitude trace")
    wf = result.windowed
    bx.plot(t, result.overlay_windowed_nm, color="tab:purple", lw=1.2,
            label=f"windowed fit (paper): α={wf.alpha:.4g}, δ={wf.delta:.4g}, ε={wf.epsilon:.4g}")
    if result.trimer is not None:
        v = result.trimer.values
        bx.plot(t, result.overlay_nm, color="r", lw=1.2,
                label=f"global fit, three oscillators: α={v['alpha']:.4g}, δ={v['delta']:.4g}, "
                      f"ε={v['epsilon']:.4g}")
    bx.set_xlabel("t (µs)")
    bx.set_ylabel("amplitude (nm)")
    bx.legend(fontsize=7)
    fig.tight_layout()
    path = Path(path)
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=120, format="png"))
    plt.close(fig)
    return path
