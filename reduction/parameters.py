"""A-priori parameters of the discrete ring from the plate's operators (sec:comsol):
the trimer's ω, k, δ, ε, α (eq:trimereomwithalpha) and the A1 singlets near 3ω1, of a
prepared plate or of the plate a run configuration describes.
"""
from __future__ import annotations

import functools
import json

import numpy as np

from fem.config import PLATE_FIELDS, SimulationConfig
from fem.modal import DEFAULT_MODES
from fem.modal_operators import modal_operators
from fem.simulation import Simulation
from fem.units import NM_PER_UM

from reduced.model import TrimerParams

from .internal_resonance import internal_resonance


def discrete_parameters(sim: Simulation, with_internal_resonance: bool = False,
                        resonance_modes: int = DEFAULT_MODES) -> dict:
    """A-priori parameters of the discrete ring (eq:trimereomwithalpha) from the FEM
    operators.

    Localised resonator coordinates from the ring's lowest band of N modes (the in-phase
    φ0 and the doublets m = 1 … (N − 1)/2, each rotated to φ_m,s symmetric / φ_m,a
    antisymmetric about region 0's axis),
    ψ_j = [φ0 + √2 Σ_m (cos(2πmj/N) φ_m,s + sin(2πmj/N) φ_m,a)]/√N, M-orthonormal (for the
    trimer K = ω0²[(1 + 2k) I − k (J − I)] in them exactly). Ω = ω0 (the time unit),
    ω = ω1/ω0 of the pumped doublet and k from it by the ring formula
    (:meth:`reduced.model.TrimerParams.coupling_for`; for the trimer the off-diagonal of
    K/ω0²); the prestress modulation of region j gives δ = (ψ_jᵀ ΔK_j ψ_j)/ω0² per unit δ′
    on its own resonator and the leak onto its neighbours; ε = α_dM/ω0; and
    α = A_jjjj/ω0² from the stretching quartic, with lengths measured as centroid
    displacement (1/nm²). ``with_internal_resonance`` adds ``internal_resonance``: the A1
    singlets near 3ω1 among the lowest ``resonance_modes`` (:mod:`fem.internal_resonance`).
    """
    n = sim.trimesh.n_regions
    ops = modal_operators(sim, n)          # the band's Galerkin operators, from the cache
    b = _localising(sim, n)                # ψ = Φ b
    w0, w1 = sim.omega0, sim.omega1
    k_psi = b.T @ ops.k0 @ b / w0 ** 2
    d = [b.T @ ops.region_stiffness[j] @ b / w0 ** 2 for j in range(n)]
    delta = float(np.mean([d[j][j, j] for j in range(n)]))
    neighbour = float(np.mean([d[j][(j + 1) % n, (j + 1) % n] for j in range(n)]))
    # the pump's coupling of the doublet m to itself, δ = |(1/N) Σ_j e^{iβ_j} vᵀ D_j v|
    # with v_l = e^{2πiml/N}: the whole D_j, off-diagonal leaks included (a local pump δ
    # on each resonator gives δ)
    v = np.exp(2j * np.pi * ((n - 1) // 2) * np.arange(n) / n)
    pumped = float(abs(np.mean([np.exp(2j * np.pi * j / n) * (v @ d[j] @ v)
                                for j in range(n)])))
    # quartic in ψ coordinates, U_ψ(x) = U_Φ(b x): f(x = e_j) = bᵀ f_Φ(b e_j), and the
    # cross terms for scale
    stretch = ops.stretching()
    cubic = np.array([b.T @ stretch.force(b @ e) for e in np.eye(n)])
    a_self = float(np.mean(np.diag(cubic)))
    centroid = np.abs(np.diag(ops.probe @ b)) * NM_PER_UM   # nm of centroid motion per unit x
    alpha = a_self / w0 ** 2 / float(np.mean(centroid)) ** 2
    nearest = float(-np.mean([k_psi[j, (j + 1) % n] for j in range(n)]))
    out = {
        "omega": w1 / w0, "resonators": n,
        # the trimer's K/ω0² is exactly of the ring's form; a larger ring's band has
        # longer-range couplings too: k is the one that puts the pumped doublet at ω1
        "k": float(-np.mean(k_psi[~np.eye(n, dtype=bool)])) if n == 3
        else float(TrimerParams.coupling_for(w1 / w0, n)),
        "nearest_neighbour_k": nearest,
        "delta_per_delta_prime": delta, "neighbour_delta_per_delta_prime": neighbour,
        "pumped_delta_per_delta_prime": pumped,
        "epsilon": sim.cfg.damping(w1).epsilon(w1, w0),
        "alpha": alpha, "alpha_unit": "1/nm² of centroid displacement",
        "cubic_cross_to_self": float(np.abs(cubic - np.diag(np.diag(cubic))).max() / a_self),
        "omega0_rad_per_us": w0, "omega1_rad_per_us": w1,
        "prestress_model": sim.cfg.prestress_model,
    }
    if with_internal_resonance:     # an eigen study of the resonance modes: only where asked
        out["internal_resonance"] = internal_resonance(sim, ops.phi @ b / centroid, w1 / w0,
                                                       n_modes=resonance_modes)
    return out


def pumped_delta_per_delta_prime(par: dict) -> float:
    """δ of the pumped doublet per unit δ′ (eq:trimereomwithalpha), from
    :func:`discrete_parameters`' ``par``: for the trimer the own region's modulation minus
    the neighbours' leak (as the paper), for a larger ring the projection of the whole
    modulation on its pumped doublet (``pumped_delta_per_delta_prime``)."""
    own, leak = par["delta_per_delta_prime"], par["neighbour_delta_per_delta_prime"]
    return own - leak if int(par.get("resonators", 3)) == 3 else par["pumped_delta_per_delta_prime"]


def _localising(sim: Simulation, n: int) -> np.ndarray:
    """B with ψ = Φ B: the lowest band's modes (in-phase, then each doublet m rotated
    symmetric/antisymmetric about region 0's axis) to the N localised coordinates.
    ValueError where the lowest N modes are not that band (labels 0, 1, 1, 2, 2, …)."""
    from fem.eigen import canonical_pair

    labels = list(sim.modes.labels[:n])
    band = [0] + [m for m in range(1, n // 2 + 1) for _ in range(2)][: n - 1]
    if labels != band:
        raise ValueError(f"the lowest {n} modes are not the ring's band (C_N labels {labels}, "
                         f"expected {band}): no localised resonator coordinates")
    th = 2 * np.pi * np.arange(n) / n
    rows, rot = [np.ones(n)], np.eye(n)
    probe = sim.ops.centroid_probe @ sim.modes.modes[:, :n]
    for m in range(1, n // 2 + 1):
        i = 2 * m - 1
        if n > 3:     # the trimer's one doublet is the pumped one, already canonical
            pair = probe[:, i:i + 2]
            rotated, _ = canonical_pair(pair, np.eye(n), m)
            rot[i:i + 2, i:i + 2] = np.linalg.lstsq(pair, rotated, rcond=None)[0]
        rows += [np.sqrt(2) * np.cos(m * th), np.sqrt(2) * np.sin(m * th)]
    return rot @ np.vstack(rows) / np.sqrt(n)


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
