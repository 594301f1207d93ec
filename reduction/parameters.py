"""A-priori parameters of the discrete ring from the plate's operators (sec:comsol):
the trimer's ω, k, δ, ε, α (eq:trimereomwithalpha) and the A1 singlets near 3ω1, of a
prepared plate or of the plate a run configuration describes.
"""
from __future__ import annotations

import functools
import json

import numpy as np

from fem.config import PLATE_FIELDS, SimulationConfig
from fem.modal import DEFAULT_MODES, ModalModel
from fem.quartic import StretchingQuartic
from fem.simulation import Simulation
from fem.units import NM_PER_UM

from .internal_resonance import internal_resonance


def discrete_parameters(sim: Simulation, with_internal_resonance: bool = False,
                        resonance_modes: int = DEFAULT_MODES) -> dict:
    """A-priori parameters of the discrete trimer (eq:trimereomwithalpha) from the FEM operators.

    Localised resonator coordinates from the three lowest modes (in-phase φ0, and the
    pair φ1 symmetric / φ2 antisymmetric about region 0's axis),
    ψ_j = [φ0 + √2 (cos(2πj/3) φ1 + sin(2πj/3) φ2)]/√3, M-orthonormal. In them
    K = ω0²[(1 + 2k) I − k (J − I)] exactly, so Ω = ω0 (the time unit), ω = ω1/ω0 and k is
    the off-diagonal of K/ω0²; the prestress modulation of region j gives
    δ = (ψ_jᵀ ΔK_j ψ_j)/ω0² per unit δ′; ε = α_dM/ω0; and α = A_jjjj/ω0² from the
    stretching quartic, with lengths measured as centroid displacement (1/nm²).
    ``with_internal_resonance`` adds ``internal_resonance``: the A1 singlets near 3ω1
    among the lowest ``resonance_modes`` (:mod:`fem.internal_resonance`).
    """
    n = sim.trimesh.n_regions
    if n != 3:
        raise ValueError(f"the localised basis is built from one travelling pair: a trimer, "
                         f"not {n} regions")
    model = ModalModel(sim, n)
    phi = model.phi
    th = 2 * np.pi * np.arange(n) / n
    B = np.vstack([np.ones(n), np.sqrt(2) * np.cos(th), np.sqrt(2) * np.sin(th)]) / np.sqrt(n)
    psi = phi @ B                                        # columns ψ_j, free coordinates
    p = sim.plate
    w0, w1 = sim.omega0, sim.omega1
    ops = p.operators
    k_psi = psi.T @ (ops.k0 @ psi) / w0 ** 2
    d = [psi.T @ (ops.region_stiffness[j] @ psi) / w0 ** 2 for j in range(n)]
    delta = float(np.mean([d[j][j, j] for j in range(n)]))
    neighbour = float(np.mean([d[j][(j + 1) % n, (j + 1) % n] for j in range(n)]))
    # quartic in ψ coordinates: U_nl(x) for x = e_j, and the cross terms for scale
    stretch = StretchingQuartic(p, psi)
    cubic = np.array([stretch.force(e) for e in np.eye(n)])        # f(x = e_j)
    a_self = float(np.mean(np.diag(cubic)))
    centroid = np.abs(np.diag(ops.probe @ psi)) * NM_PER_UM   # nm of centroid motion per unit x
    alpha = a_self / w0 ** 2 / float(np.mean(centroid)) ** 2
    out = {
        "omega": w1 / w0, "k": float(-np.mean(k_psi[~np.eye(n, dtype=bool)])),
        "delta_per_delta_prime": delta, "neighbour_delta_per_delta_prime": neighbour,
        "epsilon": ops.rayleigh.epsilon(w1, w0),
        "alpha": alpha, "alpha_unit": "1/nm² of centroid displacement",
        "cubic_cross_to_self": float(np.abs(cubic - np.diag(np.diag(cubic))).max() / a_self),
        "omega0_rad_per_us": w0, "omega1_rad_per_us": w1,
        "prestress_model": ops.description["prestress_model"],
    }
    if with_internal_resonance:     # an eigen study of the resonance modes: only where asked
        out["internal_resonance"] = internal_resonance(sim, psi / centroid, w1 / w0,
                                                       n_modes=resonance_modes)
    return out


def pumped_delta_per_delta_prime(par: dict) -> float:
    """δ of the travelling pair per unit δ′ (eq:trimereomwithalpha): the own region's
    modulation minus the neighbours' leak, from :func:`discrete_parameters`' ``par``."""
    return par["delta_per_delta_prime"] - par["neighbour_delta_per_delta_prime"]


def plate_of_run(config: dict) -> Simulation:
    """The plate a run configuration describes (its :data:`fem.config.PLATE_FIELDS`:
    mesh, material, prestress, damping), pumped at 2ω1 without the transient's frequency
    corrections: what the a-priori quantities of its modes are computed on. Built once
    per process and plate description (3.6 s on `paper` from the cache): the fit's
    singlets, and each δ′ of a sweep's resonance factors, ask for the same plate;
    nothing writes to a Simulation."""
    keep = {k: config[k] for k in PLATE_FIELDS if k in config}
    return _plate(json.dumps(keep, sort_keys=True))


@functools.lru_cache(maxsize=2)
def _plate(keep_json: str) -> Simulation:
    return Simulation(SimulationConfig.from_dict({**json.loads(keep_json),
                                                  "frequency_correction": False,
                                                  "prewarp_modes": 0}))


def run_singlets(config: dict, n_modes: int = DEFAULT_MODES) -> list[dict]:
    """The A1 singlets near 3ω1 (``internal_resonance`` of :func:`discrete_parameters`)
    of the plate a run configuration describes (:func:`plate_of_run`),
    searched among its lowest ``n_modes`` modes (a modal run: its own N)."""
    return discrete_parameters(plate_of_run(config), with_internal_resonance=True,
                               resonance_modes=n_modes)["internal_resonance"]


def run_internal_resonance(prefix) -> dict | None:
    """The ``extended`` entry of a ``fit --model extended``: the A1 singlets near 3ω1 of
    the plate that run ``prefix`` simulated (a modal run: among its own lowest N modes,
    the only singlets its physics has) and the run's δ′; None when the run's
    configuration does not name its mesh and δ′."""
    from runfiles import read_run

    run = read_run(prefix)
    cfg = run.meta.get("config") or {}
    if "mesh" not in cfg or "delta_prime" not in cfg:
        return None
    model = run.meta.get("model") or {}
    n_modes = model.get("n_modes", DEFAULT_MODES) if model.get("kind") == "modal" \
        else DEFAULT_MODES
    return {"internal_resonance": run_singlets(cfg, n_modes), "delta_prime": cfg["delta_prime"],
            "modes_searched": n_modes}
