"""Centroid traces: the input of the fit, from this project's run files or a CSV export.

A CSV has the header ``time_us,w0_nm,w1_nm,w2_nm`` (other units by ``time_unit`` and
``length_unit``); a run is ``RUN.npz`` (``time_us``, ``w_nm`` of shape (3, m)) with
``RUN.json`` beside it holding ``omega0_rad_per_us`` and ``omega1_rad_per_us``.
Column j is region j, whose modulation phase is 2πj/3 (region 0 has none).
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

TIME_UNITS_US = {"us": 1.0, "ms": 1e3, "ns": 1e-3, "s": 1e6}
LENGTH_UNITS_NM = {"nm": 1.0, "pm": 1e-3, "um": 1e3, "m": 1e9}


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
    """

    time_us: np.ndarray
    w_nm: np.ndarray
    omega0_rad_per_us: float | None = None
    omega1_rad_per_us: float | None = None
    source: str = ""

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

    def require_frequencies(self):
        if self.omega0_rad_per_us is None or self.omega1_rad_per_us is None:
            raise TraceError("ω0 and ω1 are unknown: give --omega0-rad-per-us and "
                             "--omega1-rad-per-us (no run metadata found)")
        if not (self.omega0_rad_per_us > 0 and self.omega1_rad_per_us > 0):
            raise TraceError("ω0 and ω1 must be positive")

    def with_frequencies(self, omega0, omega1) -> "CentroidTraces":
        return CentroidTraces(self.time_us, self.w_nm,
                              self.omega0_rad_per_us if omega0 is None else float(omega0),
                              self.omega1_rad_per_us if omega1 is None else float(omega1),
                              self.source)


def read_csv(path, time_unit: str = "us", length_unit: str = "nm") -> CentroidTraces:
    """A CSV export: a header row naming a time column and three displacement columns."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no trace file '{path}'")
    with open(path) as fh:
        header = fh.readline().strip().lstrip("#").split(",")
    try:
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except ValueError as exc:
        raise TraceError(f"{path}: unreadable numbers ({str(exc).splitlines()[0]})") from None
    if data.shape[1] < 4:
        raise TraceError(f"{path}: need a time column and three displacement columns "
                         f"(w0, w1, w2), found {data.shape[1]} column(s) ({','.join(header)})")
    if time_unit not in TIME_UNITS_US or length_unit not in LENGTH_UNITS_NM:
        raise TraceError(f"unknown unit: time in {list(TIME_UNITS_US)}, length in "
                         f"{list(LENGTH_UNITS_NM)}")
    return CentroidTraces(data[:, 0] * TIME_UNITS_US[time_unit],
                          data[:, 1:4].T * LENGTH_UNITS_NM[length_unit], source=str(path))


def read_run(path) -> CentroidTraces:
    """This project's run: RUN.npz (time_us, w_nm) and RUN.json (ω0, ω1)."""
    path = Path(path)
    npz = path if path.suffix == ".npz" else path.with_suffix(".npz")
    if not npz.exists():
        raise FileNotFoundError(f"no run file '{npz}'")
    with np.load(npz) as data:
        if "time_us" not in data or "w_nm" not in data:
            raise TraceError(f"{npz}: needs arrays 'time_us' and 'w_nm'")
        t, w = data["time_us"], data["w_nm"]
    meta = {}
    js = npz.with_suffix(".json")
    if js.exists():
        meta = json.loads(js.read_text())
    return CentroidTraces(t, w, meta.get("omega0_rad_per_us"), meta.get("omega1_rad_per_us"),
                          str(npz))


def load_traces(path, time_unit: str = "us", length_unit: str = "nm") -> CentroidTraces:
    """A run (``.npz``/``.json``/stem) or a CSV (``.csv``)."""
    path = Path(path)
    if path.suffix.lower() == ".csv":
        return read_csv(path, time_unit, length_unit)
    if path.suffix.lower() in (".npz", ".json", ""):
        return read_run(path)
    raise TraceError(f"'{path}': expected a run (.npz/.json) or a CSV export (.csv)")


def write_csv(traces: CentroidTraces, path) -> Path:
    """Write ``time_us,w0_nm,w1_nm,w2_nm`` (atomically)."""
    from meshes.io import atomic_write

    path = Path(path)
    data = np.column_stack([traces.time_us, traces.w_nm[:3].T])
    atomic_write(path, lambda tmp: np.savetxt(tmp, data, delimiter=",",
                                              header="time_us,w0_nm,w1_nm,w2_nm", comments="",
                                              fmt="%.10g"))
    return path
