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
    problem = fit_problem(fit)
    if problem:
        raise RunFileError(f"{path}: {problem}")
    return fit


SINGLET_FIELDS = ("omega_ratio", "epsilon", "forcing", "tuning", "centroid_weight",
                  "pump_own_per_delta_prime", "pump_neighbour_per_delta_prime")
"""What an ``extended.internal_resonance`` entry holds (reduced/extended.py, Singlet)."""


def _number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and x == x and abs(x) < float("inf")


def fit_problem(fit: dict) -> str | None:
    """What makes ``fit`` unusable by ``predict``, in a few words, or None.

    Checked: the top-level values are finite numbers (R* and ω positive), the resonator
    count an odd integer ≥ 3, the model known, every global fit a table of finite values,
    and an extended fit's singlets and δ′ complete."""
    bad = [k for k in REQUIRED if not _number(fit[k])]
    if bad:
        return f"{', '.join(bad)} must be finite numbers"
    if not (fit["R_star_nm"] > 0 and fit["omega"] > 0):
        return "R_star_nm and omega must be positive"
    n = fit.get("resonators", 3)
    if not (isinstance(n, int) and not isinstance(n, bool) and n >= 3 and n % 2):
        return f"resonators must be an odd integer ≥ 3 (got {n!r})"
    if fit.get("model", "trimer") not in ("trimer", "extended"):
        return f"unknown model {fit.get('model')!r} (trimer or extended)"
    for key in ("global", "global_reduced", "global_extended"):
        if key in fit and not (isinstance(fit[key], dict) and all(
                isinstance(fit[key].get(p), dict) and _number(fit[key][p].get("value"))
                for p in ("alpha", "delta", "epsilon"))):
            return f"{key} needs alpha, delta and epsilon, each with a finite value"
    if fit.get("model") == "extended":
        ext = fit.get("extended")
        if not isinstance(ext, dict):
            return "model extended without its extended section (refit with --model extended)"
        d0, singlets = ext.get("delta_prime"), ext.get("internal_resonance")
        if not (_number(d0) and 0 < d0 < 1):
            return f"extended.delta_prime must lie in (0, 1) (got {d0!r})"
        if not (isinstance(singlets, list) and all(
                isinstance(e, dict) and all(_number(e.get(f)) for f in SINGLET_FIELDS)
                for e in singlets)):
            return ("extended.internal_resonance must be a list of singlets, each with "
                    + ", ".join(SINGLET_FIELDS))
    state = fit.get("run_state", {"state": "chiral"})
    if not (isinstance(state, dict) and isinstance(state.get("state"), str)):
        return "run_state must be a table with a state"
    return None


def source_config(fit: dict) -> dict | None:
    """The configuration of the run the fit was made from, where known."""
    src = fit.get("source")
    return src.get("config") if isinstance(src, dict) else None
