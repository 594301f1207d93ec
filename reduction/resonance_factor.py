"""The plate's resonance factor, a priori: how much the 1:3 internal resonance changes
the chiral amplitude ratio R*(δ′₁)/R*(δ′₀) (docs/modal.md).

The paper's rule (eq:newFEMfp) on a δ′₀ fit carries the three-oscillator physics — on a
plate without a mode near 3ω1 it is exact to 0.07 % — but three fitted oscillators
cannot carry the resonance: its strength depends on the phase between the chiral state
and the pump, through which the pump's and the cubic route to 3ω interfere, and that
phase is set by the plate's whole resonator block (docs/modal.md, measured). So the
factor is computed on the plate's own Galerkin model, restricted to the modes that carry
the resonance (:func:`resonant_block`), and the extended prediction is the rule times it
(fitting/predict.py ``predict_extended``).
"""
from __future__ import annotations

import time

import numpy as np

from fem.modal import ModalModel
from fem.steady import rotation_in_modes, steady_state

from .parameters import plate_of_run
from .starts import apriori_chiral_start


def degenerate_groups(model, tol: float = 1e-6) -> list[list[int]]:
    """The modes of a modal model above the ring's band (its N resonators' modes), in
    groups of equal frequency (singlets and degenerate pairs)."""
    w = np.sqrt(np.diag(model.k0))
    groups = []
    for i in range(model.sim.trimesh.n_regions, model.n):
        if groups and abs(w[i] - w[groups[-1][-1]]) < tol * w[i]:
            groups[-1].append(i)
        else:
            groups.append([i])
    return groups


def resonant_block(model, window: float = 0.05) -> dict:
    """The modes that carry the 1:3 resonance of ``model``'s plate (indices into its basis).

    * ``resonators``: the ring's band, modes 0 … N − 1 (the localised ψ_j span them;
      0–2 for the trimer);
    * ``resonant``: every mode within ``window`` of 3ω1, A1 singlets and E doublets alike
      (on ``paper``: 30, 31–32, 33), whole degenerate groups;
    * ``companions``: the lowest doublet above the resonators (3–4, at 1.38ω1 on
      ``paper``). The modulated prestress couples the travelling pair to it more strongly,
      over its distance from ω1, than to any mode outside the window, and it takes back part
      of what the pump sends to mode 30: it raises the factor by 0.5 % on ``paper``
      (docs/modal.md), while every other mode below the window moves it by ≤ 0.14 %.
    """
    groups = degenerate_groups(model)
    w = np.sqrt(np.diag(model.k0)) / (3 * model.sim.omega1)
    resonant = [i for g in groups if any(abs(w[i] - 1) < window for i in g) for i in g]
    below = [g for g in groups if len(g) == 2 and g[0] not in resonant and w[g[0]] < 1]
    return {"resonators": list(range(model.sim.trimesh.n_regions)), "resonant": resonant,
            "companions": below[0] if (resonant and below) else []}


def chiral_amplitudes(model, delta_primes) -> tuple[list[float], bool]:
    """Mean centroid amplitudes (nm) of ``model``'s chiral steady state along
    ``delta_primes``, each solve started from the last orbit (the first from the a-priori
    fixed point, :func:`~reduction.starts.apriori_chiral_start`), and whether the last is
    stable. Raises ValueError where the
    branch ends on the way (past the fold of the 1:3 resonance loop)."""
    symmetry = rotation_in_modes(model)
    amps, guess, orbit = [], None, None
    for dp in delta_primes:
        m = model.with_pump(delta_prime=float(dp))
        try:
            start = apriori_chiral_start(m) if guess is None else guess
            orbit, read = steady_state(m, "chiral", start, symmetry)
        except RuntimeError as exc:
            raise ValueError(
                f"the chiral branch followed from δ′ = {delta_primes[0]:g} ends before "
                f"δ′ = {dp:.4g} on the {model.n}-mode resonant block (past the fold of the 1:3 "
                f"resonance loop, docs/modal.md): no extended prediction there") from exc
        guess = orbit.z0
        amps.append(float(np.mean(read.amplitude_nm)))
    return amps, bool(orbit.stable)


def resonance_factor(model, delta_prime_from: float, delta_prime_to: float,
                     window: float = 0.05, steps: int = 10) -> dict:
    """How much the 1:3 resonance changes the chiral amplitude ratio R*(δ′_to)/R*(δ′_from).

    The ratio of the Galerkin model on resonators + companions + resonant modes over that
    on resonators + companions (:func:`resonant_block`; ``model.restricted``), each
    followed in ``steps`` equal δ′ steps from the a-priori discrete fixed point. Exactly
    1 where no mode lies in the window (e.g. a 12-mode model). Multiplying the paper's
    rule (which carries the three-oscillator physics: exact to 0.07 % on a plate without
    the resonance) by it gives the extended prediction (fitting/predict.py, docs/modal.md).
    """
    t0 = time.perf_counter()
    block = resonant_block(model, window)
    out = {"modes": block, "delta_prime_from": delta_prime_from,
           "delta_prime_to": delta_prime_to}
    if not block["resonant"]:
        return {**out, "factor": 1.0, "stable": None, "wall_s": time.perf_counter() - t0}
    path = np.linspace(delta_prime_from, delta_prime_to, steps + 1)
    base = block["resonators"] + block["companions"]
    with_r, stable = chiral_amplitudes(model.restricted(sorted(base + block["resonant"])),
                                       path)
    without, _ = chiral_amplitudes(model.restricted(base), path)
    ratio_with, ratio_without = with_r[-1] / with_r[0], without[-1] / without[0]
    return {**out, "factor": ratio_with / ratio_without, "ratio_with": ratio_with,
            "ratio_without": ratio_without, "stable": stable,
            "wall_s": time.perf_counter() - t0}


def run_resonance_factor(config: dict, n_modes: int, delta_prime_from: float,
                         delta_prime_to: float) -> dict:
    """:func:`resonance_factor` of the plate a run configuration describes, on its lowest
    ``n_modes`` modes (a modal run: its own N). The plate is built once per process
    (:func:`~reduction.parameters.plate_of_run`): a sweep asks for one factor per δ′."""
    model = ModalModel(plate_of_run(config), n_modes).with_pump(delta_prime=delta_prime_from)
    return resonance_factor(model, delta_prime_from, delta_prime_to)
