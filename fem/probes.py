"""Read-outs of centroid traces: steady amplitudes and phases (nm, µs, rad)."""
from __future__ import annotations

import numpy as np

from dynamics.peaks import refined_peaks

SETTLED_SPREAD = 0.02


def steady_amplitudes(t, w, fraction: float = 0.1, refine: bool = True, settled=None):
    """Mean peak value of each trace over the last ``fraction`` of the record, or None.

    Peaks are refined by a parabola through the three samples around each sampled
    maximum (``refine``), or taken as sampled (the paper's protocol, which reads low by
    up to 1 − cos(ωΔt/2)). None where the refined peaks in the window spread by more
    than 2 % (the run has not settled); ``settled`` (a list of booleans) overrides.
    """
    sel = t >= t[-1] - fraction * (t[-1] - t[0])
    out = []
    for j, x in enumerate(w):
        _, p = refined_peaks(t[sel], x[sel], refine)
        if len(p) < 3:
            out.append(None)
            continue
        unsettled = (p.max() - p.min()) > SETTLED_SPREAD * p.mean() if settled is None else \
            not settled[j]
        if unsettled:
            out.append(None)
        else:
            out.append(float(p.mean()))
    return out


def phase_steps(t, w, omega: float, fraction: float = 0.1):
    """arg(c_{j+1}/c_j) of the components c_j of each trace at angular frequency ``omega``
    over the last ``fraction`` of the record (−2π/3 for the amplified ccw state)."""
    sel = t >= t[-1] - fraction * (t[-1] - t[0])
    c = (w[:, sel] * np.exp(-1j * omega * t[sel])).mean(axis=1)
    return [float(p) for p in np.angle(np.roll(c, -1) / c)]


def hermite(t0, t1, x0, v0, x1, v1, t):
    """Cubic Hermite interpolation between two step states (fourth-order accurate)."""
    h = t1 - t0
    s = (np.asarray(t) - t0) / h
    h00, h10 = 2 * s ** 3 - 3 * s ** 2 + 1, s ** 3 - 2 * s ** 2 + s
    h01, h11 = -2 * s ** 3 + 3 * s ** 2, s ** 3 - s ** 2
    return (np.outer(x0, h00) + h * np.outer(v0, h10) + np.outer(x1, h01) + h * np.outer(v1, h11))
