"""Traces of a known discrete ring (the trimer unless ``resonators`` says), dressed as a
plate run (nm, µs, 0.01 µs sampling).

For testing the fit: the truth is known exactly. Dimensionless time τ = ω0 t; a
dimensionless length 1 is ``length_nm`` nanometres, so α in units of 1/R*² is
α_dimensionless · (R*/length_nm)². With ``internal_resonance`` (entries as
``chiral-plates modal-parameters`` gives them, lengths in centroid nm) the traces are
the extended model's (reduced/extended.py), its singlets starting at rest and read at
the centroids, x_j + Σ w_z z.
"""
from __future__ import annotations

import numpy as np

from reduced.ensemble import integrate_ensemble, uniform_times
from reduced.floquet import amplified_mode
from reduced.model import TrimerParams

from .traces import CentroidTraces


def synthetic_traces(epsilon=0.0105, delta=0.085, omega=1.0492, alpha=1.0,
                     omega0_rad_per_us=52.12, length_nm=10.0, duration_us=30.0,
                     dt_us=0.01, initial="floquet", initial_norm=1e-3, noise_nm=0.0, seed=0,
                     internal_resonance=(), delta_prime=0.1, resonators=3):
    """(CentroidTraces, truth dict) from eq:trimereomwithalpha on a ring of ``resonators``
    at the k of ω, γ = 2ω (or the extended model with the singlets of
    ``internal_resonance`` at the run's ``delta_prime``)."""
    n = resonators
    p = TrimerParams.from_omega(omega, epsilon=epsilon, delta=delta, alpha=alpha, n=n)
    model = p
    if internal_resonance:
        from reduced.extended import ExtendedParams, Singlet

        singlets = tuple(Singlet.from_apriori(e, length_nm) for e in internal_resonance)
        model = ExtendedParams(p, singlets, delta_prime)
    t_us = uniform_times(0.0, duration_us, dt_us)
    tau = omega0_rad_per_us * t_us
    if initial == "floquet":
        y0 = amplified_mode(p, initial_norm)
    else:  # a single oscillator displaced: a start that is not the chiral mode
        y0 = np.zeros(2 * n)
        y0[0] = initial_norm
    rest = np.zeros(len(internal_resonance))
    y0 = np.concatenate([y0[:n], rest, y0[n:], rest])
    res = integrate_ensemble(y0[None], model, (0.0, tau[-1]), tau, rtol=1e-9, atol=1e-12)
    readout = getattr(model, "centroid_readout", None)
    w = (readout(res.y[0]) if readout else res.y[0, :n]) * length_nm
    if noise_nm:
        w = w + np.random.default_rng(seed).normal(0.0, noise_nm, w.shape)
    traces = CentroidTraces(t_us, w, omega0_rad_per_us, omega * omega0_rad_per_us, "synthetic")
    truth = {"alpha_dimensionless": alpha, "delta": delta, "epsilon": epsilon, "omega": omega,
             "length_nm": length_nm, "params": p, "model": model}
    return traces, truth


def true_alpha_in_r_star_units(truth: dict, r_star_nm: float) -> float:
    """The generating α expressed with lengths in units of R* (the fit's unit)."""
    return truth["alpha_dimensionless"] * (r_star_nm / truth["length_nm"]) ** 2
