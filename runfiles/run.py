"""A run's files as one set: ``RUN.npz``, ``RUN.csv``, ``RUN.json`` (and a field series).

Written together by :func:`write_run`: every file is first written to a temporary file
beside its target, then all are renamed, ``RUN.json`` last; both ``RUN.npz`` and
``RUN.json`` carry the same ``run_id``, so a reader recognises a set that a crash
interrupted between renames. Read back by :func:`read_run` (traces, metadata, end
state) and :func:`read_end_state` (the start of a continuation).
"""
from __future__ import annotations

import json
import os
import shutil
import uuid
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .atomic import temp_file
from .errors import RunFileError
from .paths import RunPaths
from .tracecsv import write_trace_csv


@dataclass
class EndState:
    """Where a run ended: time (µs), free-coordinate state, the integrator's acceleration
    (None where it kept none), the pump phase reached there (rad) and the mesh key."""

    t_us: float
    y: np.ndarray
    v: np.ndarray
    a: np.ndarray | None
    pump_phase_rad: float
    mesh_key: str


@dataclass
class RunRecord:
    """Traces ``w_nm`` (regions × samples) at ``time_us``, the metadata and the end state."""

    time_us: np.ndarray
    w_nm: np.ndarray
    meta: dict = field(default_factory=dict)
    end: EndState | None = None
    source: str = ""


def _npz_arrays(record: RunRecord, run_id: str) -> dict:
    out = {"time_us": record.time_us, "w_nm": record.w_nm, "run_id": run_id}
    e = record.end
    if e is not None:
        out.update(final_y=e.y, final_v=e.v, final_t_us=e.t_us,
                   final_pump_phase_rad=e.pump_phase_rad, mesh_key=e.mesh_key)
        if e.a is not None:
            out["final_a"] = e.a
    return out


def write_run(paths: RunPaths, record: RunRecord, extra_writers=()) -> list[Path]:
    """Write the run set atomically; ``extra_writers`` are (target, writer(tmp_dir)) pairs
    written and committed with it (the field series). Returns the files written."""
    run_id = uuid.uuid4().hex
    record.meta["run_id"] = run_id
    paths.stem.parent.mkdir(parents=True, exist_ok=True)
    staged = []          # (temporary, final), renamed in this order, RUN.json last

    def stage(target: Path, write):
        tmp = temp_file(target)
        staged.append((tmp, target))
        write(str(tmp))
    try:
        arrays = _npz_arrays(record, run_id)

        def write_npz(tmp):
            with open(tmp, "wb") as fh:
                np.savez(fh, **arrays)
        stage(paths.npz, write_npz)
        stage(paths.csv, lambda tmp: write_trace_csv(tmp, record.time_us, record.w_nm))
        for pairs in extra_writers:          # each writes several files: (tmp, final) pairs
            staged.extend(pairs())
        stage(paths.json, lambda tmp: Path(tmp).write_text(json.dumps(record.meta, indent=2)))
    except BaseException:
        for tmp, _ in staged:
            Path(tmp).unlink(missing_ok=True)
        _remove_staging_dirs(staged)
        raise
    for tmp, target in staged:
        os.replace(tmp, target)
    _remove_staging_dirs(staged)
    return [target for _, target in staged]


def _remove_staging_dirs(staged) -> None:
    """Folders a writer staged several files in (``*.tmpdir``), once emptied."""
    for d in {Path(tmp).parent for tmp, _ in staged}:
        if d.name.endswith(".tmpdir"):
            shutil.rmtree(d, ignore_errors=True)


def load_npz(path: Path, what: str) -> dict:
    """Every array of the .npz at ``path``, or a one-line :class:`RunFileError`."""
    if path.is_dir():
        raise RunFileError(f"{what} '{path}' is a directory")
    if not path.exists():
        raise RunFileError(f"no {what} '{path}'")
    try:
        with np.load(path, allow_pickle=False) as data:
            return {k: data[k] for k in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        raise RunFileError(f"{what} '{path}' is not a readable .npz (truncated or foreign: "
                           f"{type(exc).__name__})") from None


def trace_problem(t: np.ndarray, w: np.ndarray, meta: dict) -> str:
    """What is wrong with a run's traces, or with its metadata against them ("" if
    nothing): samples and times of different lengths, times that do not increase,
    values that are not finite, a number of regions or a span that RUN.json contradicts
    (a completed run covers its duration to two output intervals)."""
    if w.ndim != 2 or t.ndim != 1 or w.shape[1] != len(t):
        return f"traces of shape {w.shape} do not match {t.shape[0]} times"
    if len(t) > 1 and not np.all(np.diff(t) > 0):
        return "its times do not increase"
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(w))):
        return "its traces hold values that are not finite"
    regions = (meta.get("mesh") or {}).get("regions")
    amplitudes = (meta.get("results") or {}).get("steady_amplitude_nm")
    for what, n in (("its mesh", regions), ("its steady amplitudes",
                                             len(amplitudes) if amplitudes else None)):
        if n is not None and n != w.shape[0]:
            return f"{w.shape[0]} traces where RUN.json ({what}) says {n} regions"
    cfg = meta.get("config") or {}
    duration, interval = cfg.get("duration_us"), cfg.get("output_interval_us")
    if meta.get("status") == "completed" and duration and interval and len(t) > 1 and \
            abs((t[-1] - t[0]) - duration) > 2 * interval + 1e-9 * duration:
        return (f"its traces span {t[-1] - t[0]:.6g} µs where RUN.json says a completed run "
                f"of {duration:g} µs")
    return ""


def read_run(prefix) -> RunRecord:
    """The run at ``prefix`` (the stem or any of its files): traces, metadata, end state."""
    paths = RunPaths.from_prefix(prefix)
    data = load_npz(paths.npz, "run file")
    if "time_us" not in data or "w_nm" not in data:
        raise RunFileError(f"{paths.npz} is not a run file: it lacks 'time_us' and 'w_nm'")
    meta = {}
    if paths.json.exists():
        try:
            meta = json.loads(paths.json.read_text())
        except (ValueError, UnicodeDecodeError):
            raise RunFileError(f"{paths.json} is not readable JSON (truncated?)") from None
        if not isinstance(meta, dict):
            raise RunFileError(f"{paths.json} is not a run's metadata")
        npz_id, json_id = data.get("run_id"), meta.get("run_id")
        if npz_id is not None and json_id is not None and str(npz_id) != json_id:
            raise RunFileError(f"{paths.json} and {paths.npz} belong to different runs "
                               "(an interrupted write?)")
    problem = trace_problem(np.asarray(data["time_us"], float), np.asarray(data["w_nm"], float),
                            meta)
    if problem:
        raise RunFileError(f"{paths.npz}: {problem}")
    end = None
    if {"final_y", "final_v", "final_t_us", "final_pump_phase_rad", "mesh_key"} <= set(data):
        end = EndState(float(data["final_t_us"]), data["final_y"], data["final_v"],
                       data.get("final_a"), float(data["final_pump_phase_rad"]),
                       str(data["mesh_key"]))
    return RunRecord(np.asarray(data["time_us"], float), np.asarray(data["w_nm"], float), meta,
                     end, str(paths.npz))


def read_end_state(prefix, mesh_key: str) -> EndState:
    """The end of a previous run on the mesh ``mesh_key``: the start of a continuation."""
    paths = RunPaths.from_prefix(prefix)
    try:
        record = read_run(paths.stem)
    except RunFileError as exc:
        raise RunFileError(f"initial run: {exc}") from None
    if record.end is None:
        raise RunFileError(f"initial run '{paths.npz}' keeps no end state (not a run file of "
                           "this version)")
    if record.end.mesh_key != mesh_key:
        raise RunFileError(f"initial run '{paths.npz}' was run on another mesh")
    return record.end
