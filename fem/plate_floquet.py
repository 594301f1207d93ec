"""Floquet multipliers of the full plate about a harmonic-balance orbit
(:class:`fem.harmonic_balance.HarmonicOrbit`), on a basis of its modes: the stability the
``steady --model fem`` and ``continuation --model fem`` answers report."""
from __future__ import annotations

import numpy as np

from dynamics.periodic import monodromy

from .eigen import CLOSED_SPAN, rotation_on_basis
from .harmonic_balance import HarmonicOrbit


def projected_tangents(orbit: HarmonicOrbit, phi: np.ndarray, ts) -> np.ndarray:
    """Φᵀ K(t) Φ at the times ``ts`` (len(ts), m, m): the plate's exact condensed tangent
    along ``orbit`` (K_lin(t) plus the stretching's derivative at y(t)) on the span of
    ``phi``, symmetrised (it is symmetric up to round-off).

    K_lin(t) = K0 + δ′(cos g K_c − sin g K_s) is projected once, its three parts; the
    stretching's part comes as Gram matrices of the points' fields
    (:meth:`VonKarmanPlate.projected_stretching_tangents`): one in-plane solve of m
    right-hand sides a time."""
    p, plate = orbit.problem, orbit.problem.plate
    ts = np.asarray(ts)
    k0, kc, ks = (phi.T @ (k @ phi) for k in (plate.k_lin0, plate.k_cos, plate.k_sin))
    g = np.array([plate.modulation.phase(t) for t in ts])[:, None, None]
    kq = k0 + p.delta_prime * (np.cos(g) * kc - np.sin(g) * ks)
    if plate.nonlinear:
        kq = kq + plate.projected_stretching_tangents(orbit.sample(ts), phi)
    return 0.5 * (kq + kq.transpose(0, 2, 1))


SYMMETRY_MATCH = 1e-9
"""A sample Φᵀ K Φ one ring step T/2N later that its rotation matches to this (relative,
max entry) makes the rest follow by rotation (:func:`cycle_tangents`)."""


def cycle_tangents(orbit: HarmonicOrbit, phi: np.ndarray, ns: int) -> np.ndarray | None:
    """Φᵀ K(t) Φ at the ``ns`` samples t_k = k T/(2 ns) from those of the first ring step
    T/2N, or None where the orbit or the basis lacks the symmetry.

    A chiral orbit obeys y(t + T/2N) = −𝓡 y(t) (docs/steady.md) and the pump turns with it,
    so K(t + T/2N) is K(t) turned by one region: on a rotation-invariant span, R K Rᵀ or
    Rᵀ K R with R the rotation's matrix there. The sample one step on is computed too and
    must match (:data:`SYMMETRY_MATCH`), which also checks that the orbit is the chiral
    one; then N times fewer in-plane solves are needed.
    """
    p, plate = orbit.problem, orbit.problem.plate
    n = plate.n_regions
    if ns % n:
        return None
    r, miss = rotation_on_basis(plate.ops, phi)
    if miss > CLOSED_SPAN:
        return None
    step = ns // n
    ts = np.arange(ns) * (0.5 * p.basis.period / ns)
    first = projected_tangents(orbit, phi, ts[:step + 1])
    scale = np.abs(first[step]).max()
    for turn in (lambda k: r @ k @ r.T, lambda k: r.T @ k @ r):
        if np.abs(turn(first[0]) - first[step]).max() <= SYMMETRY_MATCH * scale:
            out = [first[:step]]
            for _ in range(n - 1):
                out.append(np.array([turn(k) for k in out[-1]]))
            return np.concatenate(out)
    return None


def floquet_multipliers(orbit: HarmonicOrbit, phi: np.ndarray, rtol: float = 1e-10) -> np.ndarray:
    """Floquet multipliers over the period T of the plate linearised about ``orbit``,
    projected on the span of ``phi`` (M-orthonormal, free coordinates), by decreasing
    modulus.

    The tangent K(t) = K_lin(t) + ∂f_nl(y(t)) is exact (condensed) at the samples; quadratic
    in the odd-harmonic orbit, it has the period T/2 and harmonics of 2ω up to h_max, so
    any ns ≥ 2h_max + 1 samples of Φᵀ K Φ over T/2 give it exactly at every t. On a
    chiral orbit ns is a multiple of N and the samples after the first ring step follow
    by rotation (:func:`cycle_tangents`); otherwise ns = 2h_max + 2, all computed. The
    monodromy of q̈ + Φᵀ C Φ q̇ + Φᵀ K(t) Φ q = 0 over T/2
    (:func:`dynamics.periodic.monodromy`) squared is that of T.
    """
    p, plate = orbit.problem, orbit.problem.plate
    half = 0.5 * p.basis.period
    need = 2 * max(max(p.basis.harmonics), 1) + 1
    ns = -(-need // plate.n_regions) * plate.n_regions
    kq = cycle_tangents(orbit, phi, ns)
    if kq is None:
        ns = need + 1
        kq = projected_tangents(orbit, phi, np.arange(ns) * (half / ns))
    m = phi.shape[1]
    spec = np.fft.rfft(kq, axis=0) / ns
    weights = np.full(len(spec), 2.0)
    weights[0] = 1.0
    if ns % 2 == 0:
        weights[-1] = 1.0
    harm = np.arange(len(spec))

    class Linearised:                      # q̈ + Φᵀ C Φ q̇ + K_q(t) q = 0 (the protocol's)
        mass, damping = np.eye(m), phi.T @ (plate.operators.damping @ phi)

        @staticmethod
        def tangent(q, t):
            return np.real(np.tensordot(weights * np.exp(1j * harm * (2 * np.pi / half) * t),
                                        spec, 1))

        @staticmethod
        def force(q, t):
            return Linearised.tangent(q, t) @ q

    mu = np.linalg.eigvals(monodromy(Linearised, 0.0, half, rtol)) ** 2
    return mu[np.argsort(-np.abs(mu))]
