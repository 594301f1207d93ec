"""Predicting the steady amplitude of a new simulation (app:comsolfit, eq:newFEMfp).

R*₁ = R*₀ · r*(α₁, δ₁, ε₁, ω₁) / r*(α₀, δ₀, ε₀, ω₀), with each new discrete parameter
scaled by the ratio of the new to the old simulation parameter
(eq:newtrimerparamsalpha … eq:newtrimerparamsomega); r* is eq:trimerfpwithalpha.
"""
from __future__ import annotations

import numpy as np

from reduced.averaging import fixed_point_amplitude
from reduced.model import TrimerParams

PARAMETERS = ("alpha", "delta", "epsilon", "omega")


def trimer_of(params: dict) -> TrimerParams:
    """The resonant ring (``resonators``, 3 unless given) of fitted ``alpha``, ``delta``,
    ``epsilon`` and ``omega``."""
    return TrimerParams.from_omega(params["omega"], epsilon=params["epsilon"],
                                   delta=params["delta"], alpha=params["alpha"],
                                   n=int(params.get("resonators", 3)))


def fit_parameters(fit: dict, use: str = "global") -> dict:
    """α, δ, ε and ω of a fit (the dict of ``chiral-plates fit --json`` / FIT.json): the
    global fit's values, the extended model's (``use="extended"``: key ``global_extended``
    of ``fit --model extended``, the global ones where the plate has no singlet to fit
    with), or (``use="windowed"``) the paper's windowed ones at its top level."""
    if use in ("global", "extended"):
        key = "global_extended" if use == "extended" and "global_extended" in fit else "global"
        params = {k: fit[key][k]["value"] for k in ("alpha", "delta", "epsilon")}
    else:
        params = {k: fit[k] for k in ("alpha", "delta", "epsilon")}
    params["omega"] = fit["omega"]
    params["resonators"] = int(fit.get("resonators", 3))
    return params


def scaled_parameters(params: dict, ratios: dict) -> dict:
    """Discrete parameters scaled by the simulation-parameter ratios (α′₁/α′₀, …)."""
    out = {k: params[k] * ratios.get(k, 1.0) for k in PARAMETERS}
    if "resonators" in params:
        out["resonators"] = params["resonators"]
    return out


def predict_steady_amplitude(r_star_nm: float, params: dict, ratios: dict) -> dict:
    """R*₁ in nm and the discrete parameters it comes from.

    Parameters
    ----------
    r_star_nm
        R*₀, the fitted steady amplitude (nm).
    params
        Fitted ``alpha``, ``delta``, ``epsilon``, ``omega`` (α in units of 1/R*₀²).
    ratios
        New/old ratios of the simulation parameters, keys among alpha, delta, epsilon, omega.
    """
    old = fixed_point_amplitude(trimer_of(params))
    new_params = scaled_parameters(params, ratios)
    new = fixed_point_amplitude(trimer_of(new_params))
    if not (np.isfinite(old) and np.isfinite(new)):
        raise ValueError("no steady state for the old or the new parameters (below threshold)")
    return {"R_star_nm": r_star_nm * new / old, "r_star_ratio": new / old,
            "parameters_old": dict(params), "parameters_new": new_params}


def predict_extended(r_star_nm: float, params: dict, internal_resonance: list, delta_prime: float,
                     ratio: float, resonance_factor: float | None = None) -> dict:
    """R*₁ in nm by the extended discrete model (reduced/extended.py): the trimer of
    ``params`` (the extended global fit's, or the trimer's) plus the plate's A1 singlets
    near 3ω with their a-priori couplings (``internal_resonance`` of ``chiral-plates
    modal-parameters``, lengths in centroid nm), the pump — δ and the simulation's δ′
    together — scaled by ``ratio``.

    ``R_star_nm``: the paper's rule times the plate's ``resonance_factor`` where it is
    given (:func:`fem.resonance_factor.resonance_factor`: the resonance's change of the
    amplitude ratio on the plate's resonators, the modes near 3ω1 and the first higher
    doublet, all a priori), else times ``singlet_factor``. The fitted α, δ, ε keep the
    averaged theory whose scaling the plate follows (docs/modal.md: on a plate without a
    singlet the rule is exact to 0.07 %, the trimer's own orbit 0.29 % low); the factor
    adds the resonance, which three fitted oscillators cannot carry (docs/modal.md).
    ``R_star_nm_singlets``: the rule times ``singlet_factor``, the extended orbit's
    amplitude ratio over the same orbit solver's ratio without singlets: the trimer and
    its A1 singlets alone. With no singlets (or zero couplings) both are the rule exactly.
    ``R_star_nm_orbit``: the extended model's own chiral orbit, R*₀ times its ratio — what
    a simulation of the model itself gives. ``R_star_nm_averaged``: the chiral fixed
    point of its slow flow with the 1:3 terms (reduced/extended_averaging.py), which is
    the paper's rule exactly without singlets — an independent path to ``R_star_nm_singlets``.
    """
    from reduced.extended import ExtendedParams, Singlet, predict_ratio
    from reduced.extended_averaging import predict_ratio_averaged

    rule = predict_steady_amplitude(r_star_nm, params, {"delta": ratio})
    singlets = tuple(Singlet.from_apriori(e, r_star_nm) for e in internal_resonance)
    trimer = trimer_of(params)
    model = ExtendedParams(trimer, singlets, delta_prime)
    with_z = predict_ratio(model, ratio)
    averaged = r_star_nm * predict_ratio_averaged(model, ratio)["ratio"]
    # without singlets the rule itself (the orbit ratio over itself, bar round-off)
    factor = (with_z["ratio"] / predict_ratio(ExtendedParams(trimer, (), delta_prime), ratio)["ratio"]
              if singlets else 1.0)
    used = factor if resonance_factor is None else float(resonance_factor)
    return {"R_star_nm": rule["R_star_nm"] * used, "r_star_ratio": rule["r_star_ratio"] * used,
            "R_star_nm_singlets": rule["R_star_nm"] * factor,
            "R_star_nm_orbit": r_star_nm * with_z["ratio"], "R_star_nm_averaged": averaged,
            "singlet_factor": factor, "resonance_factor": used, "stable": with_z["stable"],
            "singlets": len(singlets)}
