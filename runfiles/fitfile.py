"""``FIT.json``: the fitted discrete parameters, and the run they came from.

Written by ``chiral-plates fit -o FIT.json``, read by ``predict`` (which takes δ′ of the
source run from it) and by ``reproduce``. The ``source`` object holds the run's path
and, where the traces came from a run file, its configuration.
"""
from __future__ import annotations

import json
from pathlib import Path

from .atomic import atomic_write
from .errors import RunFileError

FIT_FORMAT = "chiral-plates fit/1"
REQUIRED = ("alpha", "delta", "epsilon", "omega", "R_star_nm")


def save_fit(path, fit: dict) -> Path:
    """Write ``fit`` (the dict of ``chiral-plates fit --json``) atomically."""
    payload = dict(fit, format=FIT_FORMAT)
    return atomic_write(path, lambda tmp: Path(tmp).write_text(json.dumps(payload, indent=2)))


def load_fit(path) -> dict:
    """The fit at ``path``, checked to be one."""
    path = Path(path)
    if not path.is_file():
        raise RunFileError(f"no fit file '{path}'" if not path.exists() else
                           f"fit file '{path}' is not a file")
    try:
        fit = json.loads(path.read_text())
    except (ValueError, UnicodeDecodeError):
        raise RunFileError(f"{path} is not readable JSON (truncated?)") from None
    if not isinstance(fit, dict) or any(k not in fit for k in REQUIRED):
        raise RunFileError(f"{path} is not a fit written by chiral-plates fit "
                           f"(needs {', '.join(REQUIRED)})")
    return fit


def source_config(fit: dict) -> dict | None:
    """The configuration of the run the fit was made from, where known."""
    src = fit.get("source")
    return src.get("config") if isinstance(src, dict) else None
