"""The extended prediction of a new δ′ from a ``fit --model extended`` (docs/modal.md):
the paper's rule on the fit times the plate's resonance factor, a priori."""
from __future__ import annotations

from fem.modal import DEFAULT_MODES
from fitting.predict import fit_parameters, predict_extended
from runfiles.fitfile import source_config

from .resonance_factor import run_resonance_factor


def extended_prediction(fit: dict, ratio: float) -> dict:
    """``predict``'s extended model on a ``fit --model extended`` (fitting/predict.py):
    its global fit, the plate's A1 singlets, and the plate's resonance factor δ′ → ratio·δ′
    (:func:`~reduction.resonance_factor.run_resonance_factor` on the fitted run's plate, a
    priori), under ``resonance``. A fit whose source names no mesh (synthetic traces) has
    no plate: its factor is the extended model's own (``singlet_factor``)."""
    ext = fit["extended"]
    cfg = source_config(fit) or {}
    d0 = ext["delta_prime"]
    found = (run_resonance_factor(cfg, ext.get("modes_searched", DEFAULT_MODES), d0, d0 * ratio)
             if "mesh" in cfg else None)
    out = predict_extended(fit["R_star_nm"], fit_parameters(fit, "extended"),
                           ext["internal_resonance"], d0, ratio,
                           resonance_factor=None if found is None else found["factor"])
    out["resonance"] = found
    return out
