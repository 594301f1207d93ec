"""Centroid traces: the input of the fit, from this project's run files or a CSV export.

A CSV has the header ``time_us,w0_nm,w1_nm,w2_nm`` (columns by name, units from the
header or from ``time_unit``/``length_unit``: :mod:`runfiles.tracecsv`); a run is read
through :mod:`runfiles` (traces, ω0, ω1 and the configuration from its RUN.json).
Column j is region j, whose modulation phase is 2πj/3 (region 0 has none).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from runfiles import RunFileError, atomic_write
from runfiles import read_run as read_run_files
from runfiles.tracecsv import read_trace_csv, write_trace_csv

class TraceError(ValueError):
    """A trace that cannot be fitted; the message names what is missing."""


@dataclass(frozen=True)
class CentroidTraces:
    """Vertical displacement of the three region centroids.

    Attributes
    ----------
    time_us
        Sample times (µs), increasing, uniform.
    w_nm
        Displacements (nm), shape (3, m).
    omega0_rad_per_us, omega1_rad_per_us
        Frequencies of the in-phase mode and of the travelling pair (rad/µs), if known.
    source
        Where the traces came from.
    config
        The configuration of the run that made them (a run file's), if known.
    """

    time_us: np.ndarray
    w_nm: np.ndarray
    omega0_rad_per_us: float | None = None
    omega1_rad_per_us: float | None = None
    source: str = ""
    config: dict | None = None

    def __post_init__(self):
        t, w = np.asarray(self.time_us, float), np.asarray(self.w_nm, float)
        if w.ndim != 2 or w.shape[0] < 3:
            raise TraceError(f"need three displacement columns (w0, w1, w2), got shape {w.shape}")
        if w.shape[1] != t.size:
            raise TraceError("time and displacement columns differ in length")
        if t.size < 10:
            raise TraceError(f"trace has only {t.size} samples")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(w))):
            bad = int((~np.isfinite(w)).sum() + (~np.isfinite(t)).sum())
            raise TraceError(f"trace contains {bad} NaN or infinite values")
        if np.any(np.diff(t) <= 0):
            raise TraceError("time column must increase strictly")

    @property
    def omega(self) -> float:
        """ω = ω1/ω0 of the discrete model (eq:omegafromcomsol)."""
        self.require_frequencies()
        return self.omega1_rad_per_us / self.omega0_rad_per_us

    def end_state(self) -> dict:
        """The class of the state the traces end in (:func:`dynamics.readouts.classify_end_state`
        over the final tenth, read at the response frequency ω1) with ``reason``, one line
        saying why a state that is not ``chiral`` is not."""
        from dynamics import readouts as r

        self.require_frequencies()
        out = r.classify_end_state(self.time_us, self.w_nm, self.omega1_rad_per_us)
        if out["state"] == "non-chiral":
            out["reason"] = (
                "amplitudes " + " / ".join(f"{a:.4g}" for a in out["amplitude"]) + " nm, "
                f"Δφ_max {out['delta_phi_max_rad']:.3g} rad (chiral: equal to "
                f"{100 * r.CHIRAL_AMPLITUDE_SPREAD:g} %, ≤ {r.CHIRAL_TOLERANCE_RAD:g} rad)")
        else:
            out["reason"] = {
                "chiral": "equal amplitudes, phases evenly spaced",
                "unsettled": f"its peaks still change by more than {100 * r.SETTLED_SPREAD:g} % "
                             "over the final tenth",
                "decayed": f"its final amplitude is under {100 * r.DECAYED_FRACTION:g} % of its "
                           "largest"}[out["state"]]
        return out

    def require_frequencies(self):
        """Refuse traces whose ω0 and ω1 are unknown or not positive."""
        if self.omega0_rad_per_us is None or self.omega1_rad_per_us is None:
            raise TraceError("ω0 and ω1 are unknown: give --omega0-rad-per-us and "
                             "--omega1-rad-per-us (no run metadata found)")
        if not (np.isfinite(self.omega0_rad_per_us) and np.isfinite(self.omega1_rad_per_us)
                and self.omega0_rad_per_us > 0 and self.omega1_rad_per_us > 0):
            raise TraceError("ω0 and ω1 must be positive and finite")
        ratio = self.omega1_rad_per_us / self.omega0_rad_per_us
        if not 1 <= ratio < 2:
            raise TraceError(f"ω1/ω0 = {ratio:.6g} is not a trimer's spectrum (the travelling "
                             "pair lies above the in-phase mode: 1 ≤ ω1/ω0 < 2)")

    def with_frequencies(self, omega0, omega1) -> "CentroidTraces":
        """A copy with ω0 and/or ω1 given (None keeps the known value)."""
        return CentroidTraces(self.time_us, self.w_nm,
                              self.omega0_rad_per_us if omega0 is None else float(omega0),
                              self.omega1_rad_per_us if omega1 is None else float(omega1),
                              self.source, self.config)


def read_csv(path, time_unit: str | None = None, length_unit: str | None = None) -> CentroidTraces:
    """A CSV export, its columns read by name (:func:`runfiles.tracecsv.read_trace_csv`)."""
    try:
        t, w = read_trace_csv(path, time_unit, length_unit)
    except RunFileError as exc:
        raise TraceError(str(exc)) from None
    return CentroidTraces(t, w, source=str(path))


def read_run(path) -> CentroidTraces:
    """This project's run at ``path`` (its prefix or any of its files): traces, ω0 and ω1
    from its metadata, and the configuration it ran with."""
    try:
        rec = read_run_files(path)
    except RunFileError as exc:
        raise TraceError(str(exc)) from None
    meta = rec.meta
    return CentroidTraces(rec.time_us, rec.w_nm, meta.get("omega0_rad_per_us"),
                          meta.get("omega1_rad_per_us"), rec.source, meta.get("config"))


def load_traces(path, time_unit: str | None = None, length_unit: str | None = None
                ) -> CentroidTraces:
    """A CSV export (``.csv``) or a run: ``runs/d01`` written by ``simulate -o runs/d01``
    (or its .npz/.json), by the prefix rule of :class:`runfiles.RunPaths`."""
    path = Path(path)
    if path.suffix.lower() == ".csv":
        return read_csv(path, time_unit, length_unit)
    return read_run(path)


def write_csv(traces: CentroidTraces, path) -> Path:
    """Write ``time_us,w0_nm,w1_nm,w2_nm`` (atomically)."""
    return atomic_write(path, lambda tmp: write_trace_csv(tmp, traces.time_us, traces.w_nm))
