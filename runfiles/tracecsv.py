"""Centroid traces as CSV: ``time_us,w0_nm,w1_nm,w2_nm`` (one column per region).

Reading is by column name, never by position: a time column ``time`` (or ``t``) and
displacement columns ``w0``, ``w1``, … in any order, each name optionally with its unit
(``time_ms``, ``w2_pm``). A unit in the header is honoured, and a different one given
by the caller is refused; a header without units takes the caller's (default µs and
nm). Blank lines and ``#`` comment lines are skipped wherever they are.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from .errors import RunFileError

TIME_UNITS_US = {"s": 1e6, "ms": 1e3, "us": 1.0, "µs": 1.0, "ns": 1e-3}
LENGTH_UNITS_NM = {"m": 1e9, "mm": 1e6, "um": 1e3, "µm": 1e3, "nm": 1.0, "pm": 1e-3}
_COLUMN = re.compile(r"^(?P<name>time|t|w(?P<j>\d+))(?:_(?P<unit>[^_]+))?$")


def trace_header(n_regions: int) -> str:
    """``time_us,w0_nm,…,w{N−1}_nm``."""
    return "time_us," + ",".join(f"w{j}_nm" for j in range(n_regions))


def write_trace_csv(path, time_us, w_nm) -> None:
    """Write the traces with the header of :func:`trace_header` (not atomic by itself)."""
    w = np.asarray(w_nm)
    data = np.column_stack([np.asarray(time_us), w.T])
    np.savetxt(path, data, delimiter=",", comments="", header=trace_header(w.shape[0]),
               fmt="%.10g")


def _unit(found, given, table, what, path):
    if found is not None and found not in table:
        raise RunFileError(f"{path}: unknown {what} unit '{found}' (one of {', '.join(table)})")
    if found is not None and given is not None and table[found] != table[given]:
        raise RunFileError(f"{path}: the header gives the {what} in {found}, not {given}")
    return table[found if found is not None else (given or next(iter(k for k in table
                                                                     if table[k] == 1.0)))]


def _columns(header: list[str], path):
    time, regions, units = None, {}, {}
    for i, raw in enumerate(header):
        m = _COLUMN.match(raw.strip().lower())
        if m is None:
            raise RunFileError(f"{path}: unknown column '{raw.strip()}' (expected time_<unit> and "
                               "w0_<unit>, w1_<unit>, …)")
        if m["j"] is None:
            if time is not None:
                raise RunFileError(f"{path}: two time columns")
            time, units["time"] = i, m["unit"]
        else:
            j = int(m["j"])
            if j in regions:
                raise RunFileError(f"{path}: column w{j} appears twice")
            regions[j] = i
            units.setdefault("w", set()).add(m["unit"])
    if time is None:
        raise RunFileError(f"{path}: no time column (expected time_<unit>)")
    if sorted(regions) != list(range(len(regions))) or len(regions) < 3:
        raise RunFileError(f"{path}: need displacement columns w0, w1, w2, … (found "
                           f"{', '.join(f'w{j}' for j in sorted(regions)) or 'none'})")
    if len(units["w"]) > 1:
        raise RunFileError(f"{path}: the displacement columns have different units")
    return time, [regions[j] for j in range(len(regions))], units["time"], units["w"].pop()


def read_trace_csv(path, time_unit: str | None = None, length_unit: str | None = None):
    """(time_us, w_nm) of a trace CSV (see the module docstring for the rules)."""
    path = Path(path)
    if not path.is_file():
        raise RunFileError(f"no trace file '{path}'" if not path.exists() else
                           f"trace file '{path}' is not a file")
    try:
        lines = [ln for ln in path.read_text().splitlines()
                 if ln.strip() and not ln.lstrip().startswith("#")]
    except UnicodeDecodeError:
        raise RunFileError(f"{path}: not a text file") from None
    if not lines or not re.search(r"[A-Za-z]", lines[0]):
        raise RunFileError(f"{path}: no header row (expected time_us,w0_nm,w1_nm,w2_nm)")
    t_col, w_cols, t_unit, w_unit = _columns(lines[0].split(","), path)
    t_scale = _unit(t_unit, time_unit, TIME_UNITS_US, "time", path)
    w_scale = _unit(w_unit, length_unit, LENGTH_UNITS_NM, "length", path)
    try:
        data = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    except ValueError as exc:
        raise RunFileError(f"{path}: unreadable numbers ({str(exc).splitlines()[0]})") from None
    if data.size == 0 or data.shape[1] != len(lines[0].split(",")):
        raise RunFileError(f"{path}: rows do not match the header's "
                           f"{len(lines[0].split(','))} columns")
    return data[:, t_col] * t_scale, data[:, w_cols].T * w_scale
