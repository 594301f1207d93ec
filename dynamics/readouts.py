"""Read-outs of sampled oscillations (any model's traces): peaks, steady amplitudes,
phases at the response frequency, chirality, and the class of an end state.

A trace set ``w`` has one row per region (resonator), sampled at the uniform times
``t``. The response of the pumped ring oscillates at ω = Γ/2; its complex amplitude per
region comes from a lock-in over the final stretch of the record.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SETTLED_SPREAD = 0.02
"""Refined peaks over the final window spreading by more than this: not settled."""
CHIRAL_TOLERANCE_RAD = 0.1
"""Δφ_max below which (and amplitudes within :data:`CHIRAL_AMPLITUDE_SPREAD`) a state is
chiral; the settled plate and trimer states sit at ≲ 0.02 rad, non-chiral ones ≳ 1 rad."""
CHIRAL_AMPLITUDE_SPREAD = 0.05
DECAYED_FRACTION = 0.01
"""Final amplitude below this fraction of the record's largest: the state decayed."""


def _crest_spacing(x: np.ndarray) -> int:
    """Samples between two maxima at least: 0.7 of the dominant period (from the
    spectrum), so that noise on a crest does not make it two."""
    if len(x) < 16:
        return 1
    spectrum = np.abs(np.fft.rfft(x - np.mean(x)))
    k = int(np.argmax(spectrum[1:])) + 1
    return max(1, int(0.7 * len(x) / k))


def _sampled_maxima(x: np.ndarray) -> np.ndarray:
    """Indices of the sampled local maxima of x, one per crest, none at either end."""
    from scipy.signal import find_peaks     # 0.8 s to import: only where a trace is read

    idx, _ = find_peaks(x, distance=_crest_spacing(x))
    return idx[(idx > 0) & (idx < len(x) - 1)]


HARMONICS = (1, 3)
"""The refinement's local model: the fundamental and the third harmonic, which the cubic
stretching adds (the 1:3 internal resonance makes it ~1e-3 of the fundamental)."""


@dataclass(frozen=True)
class CrestWindows:
    """Where the maxima of a trace are read: each maximum from the samples
    ``centres[i] − half_width … centres[i] + half_width`` (1.1 periods) and the local
    model of :data:`HARMONICS` at angular frequency ``omega`` (1/time of ``t``).

    Fixed windows make a read-out a smooth function of the samples: a fit can read a
    model's traces in the windows of the data (a maximum moving past a sample then
    moves no window), so finite differences of its residual see no steps."""

    centres: np.ndarray
    half_width: int
    omega: float


def crest_windows(t: np.ndarray, x: np.ndarray) -> CrestWindows | None:
    """The windows of :func:`refined_peaks` round the sampled maxima of x(t); None where
    the trace has fewer than three."""
    idx = _sampled_maxima(x)
    if len(idx) < 3:
        return None
    # the period from the maxima's times, each placed by a parabola (integer sample
    # spacings alone are off by up to half a sample)
    y0, y1, y2 = x[idx - 1], x[idx], x[idx + 1]
    d = y0 - 2 * y1 + y2
    shift = np.where(d != 0, 0.5 * (y0 - y2) / np.where(d != 0, d, 1.0), 0.0)
    per = float(np.median(np.diff(idx + shift)))       # samples a period
    k = max(2, int(round(0.55 * per)))
    return CrestWindows(idx[(idx >= k) & (idx < len(x) - k)], k,
                        2 * np.pi / (per * (t[1] - t[0])))


def _design(omega: float, s: np.ndarray, derivative: int = 0) -> np.ndarray:
    """Columns cos/sin(hωs), h in :data:`HARMONICS`, and s·cos/sin(ωs) (a linear drift
    of the fundamental's amplitude), or their ``derivative``-th derivative in s."""
    cols = []
    for h in HARMONICS:
        a = h * omega
        phase = a * s + 0.5 * np.pi * derivative
        cols += [a ** derivative * np.cos(phase), a ** derivative * np.sin(phase)]
    c, sn = np.cos(omega * s), np.sin(omega * s)
    if derivative == 0:
        drift = [s * c, s * sn]
    elif derivative == 1:
        drift = [c - omega * s * sn, sn + omega * s * c]
    else:
        drift = [-2 * omega * sn - omega ** 2 * s * c, 2 * omega * c - omega ** 2 * s * sn]
    return np.column_stack(cols + drift)


def window_maxima(t: np.ndarray, x: np.ndarray, windows: CrestWindows):
    """Times and values of the maxima of x(t) in ``windows``: in each, the local model
    fitted to the samples by least squares, and its maximum within half a period of the
    window's centre (a coarse search, then Newton on its derivative, so the value is a
    smooth function of the samples)."""
    idx, k, omega = windows.centres, windows.half_width, windows.omega
    if not len(idx):
        return t[idx], x[idx]
    dt = t[1] - t[0]
    coef = np.linalg.pinv(_design(omega, np.arange(-k, k + 1) * dt)) \
        @ x[idx[:, None] + np.arange(-k, k + 1)].T                    # (columns, peaks)
    half = np.pi / omega
    coarse = np.linspace(-half, half, 65)
    s = coarse[np.argmax(_design(omega, coarse) @ coef, axis=0)]
    for _ in range(8):
        d1 = np.einsum("pc,cp->p", _design(omega, s, 1), coef)
        d2 = np.einsum("pc,cp->p", _design(omega, s, 2), coef)
        s = np.clip(s - d1 / np.where(d2 < 0, d2, -np.inf), -half, half)
    values = np.einsum("pc,cp->p", _design(omega, s), coef)
    return t[idx] + s, values


def refined_peaks(t: np.ndarray, x: np.ndarray, refine: bool = True):
    """Times and values of the local maxima of x(t) on the uniform grid ``t``.

    ``refine``: around each sampled maximum, x is fitted by least squares with
    Σ_h [a_h cos(hωs) + b_h sin(hωs)], h = 1, 3, over a window of 1.1 periods (ω from
    the spacing of the maxima), and the maximum is that of the fit
    (:func:`window_maxima` in :func:`crest_windows`). On the settled chiral orbit sampled
    at the plate's 11.5 samples a period this reads the true maximum to 4e-6; a parabola
    through three samples reads 3.7e-4 low, the raw samples up to 1 − cos(ωΔt/2) low.
    Maxima too close to either end for a window are left out.
    """
    windows = crest_windows(t, x) if refine else None
    if windows is None:
        idx = _sampled_maxima(x)
        return t[idx], x[idx]
    return window_maxima(t, x, windows)


def periodic_maxima(w) -> list[float]:
    """The maximum of each row of one period of a finely sampled periodic signal (the
    samples cover the period once, end excluded), refined by a parabola, wrapping round."""
    out = []
    for x in np.atleast_2d(w):
        i = int(np.argmax(x))
        y0, y1, y2 = x[i - 1], x[i], x[(i + 1) % len(x)]
        d = y0 - 2 * y1 + y2
        out.append(float(y1 - 0.125 * (y0 - y2) ** 2 / d if d < 0 else y1))
    return out


def _final(t, fraction: float):
    return t >= t[-1] - fraction * (t[-1] - t[0])


def steady_amplitudes(t, w, fraction: float = 0.1, refine: bool = True, settled=None):
    """Mean peak value of each trace over the last ``fraction`` of the record, or None.

    Peaks are refined (``refine``, see :func:`refined_peaks`: exact to ~1e-5 on the plate's
    traces), or taken as sampled (the paper's protocol, which reads low by up to
    1 − cos(ωΔt/2)). None where the refined peaks in the window spread by more
    than 2 % (the run has not settled); ``settled`` (a list of booleans) overrides.
    """
    sel = _final(t, fraction)
    out = []
    for j, x in enumerate(w):
        _, p = refined_peaks(t[sel], x[sel], refine)
        if len(p) < 3:
            out.append(None)
            continue
        unsettled = (p.max() - p.min()) > SETTLED_SPREAD * p.mean() if settled is None else \
            not settled[j]
        out.append(None if unsettled else float(p.mean()))
    return out


def lock_in(t, w, omega: float, fraction: float = 0.1) -> np.ndarray:
    """Complex amplitude c_j of each trace at angular frequency ``omega`` over the last
    ``fraction`` of the record: w_j ≈ Re(2 c_j e^{iωt}) in the least-squares sense."""
    return lock_in_many(t, w, [omega], fraction)[0]


def lock_in_many(t, w, omegas, fraction: float = 0.1) -> np.ndarray:
    """Complex amplitudes c_kj of each trace j at each of the distinct positive angular
    frequencies ``omegas`` (k) over the last ``fraction`` of the record, fitted together:
    w_j ≈ Σ_k Re(2 c_kj e^{iω_k t}) in the least-squares sense (a driven response's
    sidebands and a steady orbit's harmonics apart)."""
    sel = _final(t, fraction)
    # least squares on cos ωt, sin ωt: exact for a harmonic trace over any window (a plain
    # average of w e^{−iωt} leaks the e^{−2iωt} image unless the window is whole periods)
    ts = t[sel]
    omegas = np.asarray(omegas, float)
    basis = np.column_stack([f(w * ts) for w in omegas for f in (np.cos, np.sin)])
    coef, *_ = np.linalg.lstsq(basis, np.asarray(w)[:, sel].T, rcond=None)
    return 0.5 * (coef[0::2] - 1j * coef[1::2])


def phase_steps(t, w, omega: float, fraction: float = 0.1):
    """arg(c_{j+1}/c_j) of the lock-in amplitudes (−2π/3 for the amplified ccw state)."""
    c = lock_in(t, w, omega, fraction)
    return [float(p) for p in np.angle(np.roll(c, -1) / c)]


def chirality_of_phases(phases) -> float:
    """𝒞 = |Σ_j e^{iφ_j}| (app:chirality): 0 for phases spaced evenly around the ring."""
    return float(np.abs(np.sum(np.exp(1j * np.asarray(phases)))))


def delta_phi_max(chirality: float) -> float:
    """Δφ_max (rad) from 𝒞: cos Δφ_max = (2 − 𝒞²)/2."""
    return float(np.arccos(np.clip((2 - chirality ** 2) / 2, -1.0, 1.0)))


def classify_end_state(t, w, omega: float, fraction: float = 0.1) -> dict:
    """The class of the state a record ends in, from its final ``fraction``.

    ``state`` is ``chiral`` (equal amplitudes, phases spaced evenly: Δφ_max ≤ 0.1 rad),
    ``non-chiral``, ``decayed`` (final amplitude under 1 % of the record's largest) or
    ``unsettled`` (amplitudes still changing by more than 2 % over the window);
    ``direction`` is ``ccw`` (phase steps −2π/N from region j to j+1), ``cw`` or None.
    """
    t, w = np.asarray(t, float), np.asarray(w, float)
    out = {"state": "unsettled", "direction": None, "chirality": None,
           "delta_phi_max_rad": None, "phase_steps_rad": None, "amplitude": None}
    if len(t) < 20:
        return out
    peak = np.abs(w).max()
    final = np.abs(w[:, _final(t, fraction)]).max(axis=1)
    if peak == 0 or final.max() < DECAYED_FRACTION * peak:
        out["state"] = "decayed"
        return out
    amp = steady_amplitudes(t, w, fraction)
    if any(a is None for a in amp):
        return out
    c = lock_in(t, w, omega, fraction)
    chi = chirality_of_phases(np.angle(c))
    steps = np.angle(np.roll(c, -1) / c)
    spread = (max(amp) - min(amp)) / np.mean(amp)
    chiral = delta_phi_max(chi) <= CHIRAL_TOLERANCE_RAD and spread <= CHIRAL_AMPLITUDE_SPREAD
    out.update(state="chiral" if chiral else "non-chiral", chirality=chi,
               delta_phi_max_rad=delta_phi_max(chi), phase_steps_rad=[float(s) for s in steps],
               amplitude=[float(a) for a in amp])
    if chiral:
        out["direction"] = "ccw" if np.mean(steps) < 0 else "cw"
    return out
