"""The amplitude trace of app:comsolfit ("Extract a single amplitude trace").

1. local maxima of each of the traces (one per region); 2. aggregated and ordered in time;
3. piecewise-linear interpolant on a uniform grid; 4. Savitzky–Golay filter, order 2,
window ten periods 2π/ω0. Per-oscillator envelopes (steps 1 and 3 only) feed the
global fit.
"""
from __future__ import annotations

import numpy as np
from scipy.signal import savgol_filter

from dynamics.readouts import CrestWindows, crest_windows, refined_peaks, window_maxima

from .traces import TraceError


def oscillator_windows(t: np.ndarray, w: np.ndarray) -> list[CrestWindows]:
    """Each trace's crest windows (:func:`~dynamics.readouts.crest_windows`)."""
    out = []
    for x in w:
        win = crest_windows(t, x)
        if win is None:
            raise TraceError("a trace has fewer than three oscillation maxima")
        out.append(win)
    return out


def oscillator_peaks(t: np.ndarray, w: np.ndarray, lo: float = -np.inf, hi: float = np.inf,
                     windows: list[CrestWindows] | None = None):
    """The refined maxima (times, values) of each trace that lie in [lo, hi], read in
    ``windows`` (default: each trace's own)."""
    out = []
    for x, win in zip(w, windows or oscillator_windows(t, w)):
        tp, xp = window_maxima(t, x, win)
        keep = (tp >= lo) & (tp <= hi)
        if keep.sum() < 3:
            raise TraceError("a trace has fewer than three oscillation maxima")
        out.append((tp[keep], xp[keep]))
    return out


def envelopes_at(t: np.ndarray, w: np.ndarray, times, windows: list[CrestWindows]
                 ) -> np.ndarray:
    """Each trace's envelope (its maxima in ``windows``, linearly interpolated) at its
    own ``times`` (one array per trace), concatenated. With the data's windows the
    envelope of a model's traces is a smooth function of its parameters."""
    out = []
    for x, tj, win in zip(w, times, windows):
        tp, xp = window_maxima(t, x, win)
        out.append(np.interp(tj, tp, xp))
    return np.concatenate(out)


def amplitude_trace(t: np.ndarray, w: np.ndarray, omega0: float, n_grid: int | None = None):
    """The filtered single amplitude trace (grid, envelope), lengths as in ``w``.

    Raises :class:`TraceError` if the trace is shorter than the ten-period filter window.
    """
    period = 2 * np.pi / omega0
    if t[-1] - t[0] < 10 * period:
        raise TraceError(f"trace spans {t[-1] - t[0]:.3g} µs, shorter than ten periods "
                         f"2π/ω0 = {10 * period:.3g} µs")
    tp, xp = [], []
    for x in w:
        a, b = refined_peaks(t, x)
        tp.append(a)
        xp.append(b)
    tp, xp = np.concatenate(tp), np.concatenate(xp)
    order = np.argsort(tp)
    tp, xp = tp[order], xp[order]
    if len(tp) < 10:
        raise TraceError("too few oscillation maxima for an amplitude trace")
    grid = np.linspace(tp[0], tp[-1], n_grid or len(t))
    env = np.interp(grid, tp, xp)
    window = int(round(10 * period / (grid[1] - grid[0])))
    window += 1 - window % 2          # odd
    if window >= len(grid):
        raise TraceError("trace too short for the ten-period Savitzky–Golay window")
    return grid, savgol_filter(env, window, 2)
