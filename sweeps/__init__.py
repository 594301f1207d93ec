"""Sweeps and ensembles on Dask: a spec of cases (grid, list or random sample over any
fields), one Dask task per case (cheap cases batched), results keyed by their inputs so
a re-run computes only what is missing, and a tidy table written as cases finish.

This package knows nothing about plates: the caller passes the function that runs one
case (``runner(case: dict, folder: Path) -> dict``), importable by name so that Dask
workers can unpickle it. It imports dask.distributed, numpy and :mod:`runfiles`.
"""
from .run import SweepResult, open_client, run_sweep
from .spec import SpecError, SweepSpec, load_spec

__all__ = ["SpecError", "SweepSpec", "load_spec", "SweepResult", "open_client", "run_sweep"]
