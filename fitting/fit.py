"""From centroid traces to discrete-model parameters: the whole procedure of app:comsolfit.

:func:`fit_traces` is the one entry point: amplitude trace, windows, R*, the paper's
windowed fits, the global fits (three coupled oscillators; and the reduced equation),
and the reduced-equation overlay in nm against µs.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from reduced.averaging import integrate_reduced
from reduced.model import TrimerParams

from .envelope import amplitude_trace
from .global_fit import GlobalFit, fit_extended, fit_reduced, fit_trimer, initial_state
from .traces import CentroidTraces
from .windowed import WindowedFit, windowed_fit
from .windows import Windows, choose_windows


@dataclass
class FitResult:
    """Everything the fit found; ``to_dict`` is the JSON of ``chiral-plates fit``."""

    windowed: WindowedFit
    windows_us: Windows
    R_star_nm: float
    omega0_rad_per_us: float
    omega1_rad_per_us: float
    trimer: GlobalFit | None
    reduced: GlobalFit | None
    envelope_time_us: np.ndarray = field(repr=False)
    envelope_nm: np.ndarray = field(repr=False)
    overlay_time_us: np.ndarray = field(repr=False)
    overlay_nm: np.ndarray = field(repr=False)
    overlay_windowed_nm: np.ndarray = field(repr=False)
    source: str = ""
    source_config: dict | None = None
    extended: GlobalFit | None = None
    resonators: int = 3

    @property
    def omega(self) -> float:
        """ω = ω1/ω0 (eq:omegafromcomsol)."""
        return self.omega1_rad_per_us / self.omega0_rad_per_us

    def to_dict(self) -> dict:
        """The fit as JSON (``chiral-plates fit --json`` and FIT.json): the windowed values
        at the top level, ``global`` and ``global_reduced`` beside them, and ``source``
        (the traces' path and, for a run file, its configuration)."""
        w = self.windowed
        out = {"alpha": w.alpha, "delta": w.delta, "epsilon": w.epsilon, "omega": self.omega,
               "R_star_nm": self.R_star_nm, "windows_us": self.windows_us.to_dict(),
               "peak_us": self.windows_us.peak,
               "omega0_rad_per_us": self.omega0_rad_per_us,
               "omega1_rad_per_us": self.omega1_rad_per_us,
               "resonators": int(self.resonators),
               "windowed_details": w.to_dict(),
               "units": "α in units of 1/R_star_nm², time in 1/ω0",
               "source": {"path": self.source, "config": self.source_config}}
        if self.trimer is not None:
            out["global"] = self.trimer.to_dict()
        if self.reduced is not None:
            out["global_reduced"] = self.reduced.to_dict()
        if self.extended is not None:
            out["global_extended"] = self.extended.to_dict()
        return out


def fit_traces(traces: CentroidTraces, windows: dict | None = None, global_fit: bool = True,
               internal_resonance: list | None = None, delta_prime: float | None = None
               ) -> FitResult:
    """Fit the discrete trimer to ``traces`` (see the module docstring).

    Parameters
    ----------
    traces
        Centroid traces with ω0 and ω1 known.
    windows
        Optional overrides ``{"growth": (t0, t1), "ringdown": …, "converged": …}`` in µs.
    global_fit
        Also run the global fits (a few seconds).
    internal_resonance, delta_prime
        The plate's A1 singlets near 3ω1 (entries of ``chiral-plates modal-parameters``,
        lengths in centroid nm) and the run's δ′: then the extended model is fitted too
        (``extended``; its singlets a priori, rescaled to this fit's R*).
    """
    traces.require_frequencies()
    w0, omega = traces.omega0_rad_per_us, traces.omega
    t, w = traces.time_us, traces.w_nm
    grid_us, env_nm = amplitude_trace(t, w, w0)
    win = choose_windows(grid_us, env_nm, 2 * np.pi / w0, windows)
    sel = (grid_us >= win.converged[0]) & (grid_us <= win.converged[1])
    r_star = float(env_nm[sel].mean())
    # dimensionless: τ = ω0 (t − t_start), lengths in R*
    t_start = t[0]
    tau_grid = w0 * (grid_us - t_start)
    scale = lambda a: tuple(w0 * (np.asarray(a) - t_start))  # noqa: E731
    wf = windowed_fit(tau_grid, env_nm / r_star, omega, scale(win.growth), scale(win.ringdown),
                      w0 * (win.peak - t_start))
    tau = w0 * (t - t_start)
    x = w / r_star
    trimer = reduced = extended = None
    if global_fit:
        start = {"alpha": wf.alpha, "delta": wf.delta, "epsilon": wf.epsilon}
        # compare envelopes a period in from either end (no extrapolated peaks)
        inner = (tau_grid > tau_grid[0] + 2 * np.pi) & (tau_grid < tau[-1] - 2 * np.pi)
        g = tau_grid[inner][:: max(1, inner.sum() // 1500)]
        trimer = fit_trimer(tau, x, omega, start, g)
        reduced = fit_reduced(tau, x, omega, start, g, np.interp(g, tau_grid, env_nm / r_star))
        if internal_resonance:
            from reduced.extended import Singlet

            singlets = [Singlet.from_apriori(e, r_star) for e in internal_resonance]
            extended = fit_extended(tau, x, omega, trimer.values, g, singlets, delta_prime)
    # overlay: reduced equation from A(0) = ½(x(0) − iẋ(0)/ω) of region 0, the one whose
    # modulation has no phase offset
    y0 = initial_state(tau, x)
    a0 = 0.5 * (y0[0] - 1j * y0[len(x)] / omega)

    def overlay(values):
        p = TrimerParams.from_omega(omega, epsilon=values["epsilon"], delta=values["delta"],
                                    alpha=values["alpha"], n=len(x))
        return 2 * np.abs(integrate_reduced(p, a0, tau)) * r_star

    windowed_curve = overlay({"alpha": wf.alpha, "delta": wf.delta, "epsilon": wf.epsilon})
    best = overlay(trimer.values) if trimer else windowed_curve
    return FitResult(wf, win, r_star, w0, traces.omega1_rad_per_us, trimer, reduced, grid_us,
                     env_nm, t, best, windowed_curve, traces.source, traces.config, extended,
                     len(x))
