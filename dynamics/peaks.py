"""Maxima of sampled oscillations, the read-out of every amplitude in the project."""
from __future__ import annotations

import numpy as np
from scipy.signal import find_peaks


def refined_peaks(t: np.ndarray, x: np.ndarray, refine: bool = True):
    """Times and values of the interior local maxima of x(t) on the uniform grid ``t``.

    ``refine``: each maximum is moved to the vertex of the parabola through the three
    samples around it (sampled maxima read low by up to 1 − cos(ωΔt/2)).
    """
    idx, _ = find_peaks(x)
    idx = idx[(idx > 0) & (idx < len(x) - 1)]
    if not refine:
        return t[idx], x[idx]
    y0, y1, y2 = x[idx - 1], x[idx], x[idx + 1]
    d = y0 - 2 * y1 + y2
    s = np.where(d != 0, 0.5 * (y0 - y2) / np.where(d != 0, d, 1.0), 0.0)
    return t[idx] + s * (t[1] - t[0]), y1 - 0.25 * (y0 - y2) * s
