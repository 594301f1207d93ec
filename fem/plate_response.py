"""The full plate's linear response (docs/response.md).

About w = 0 the plate is linear and T = 4π/Γ-periodic,
K(t) = K0 + δ′(cos(Γt + φ) K_c − sin(Γt + φ) K_s) (:mod:`fem.parametric`), so its Fourier
coefficients in Ω = Γ/2 are exactly K_0 = K0 and K_{±2} = δ′ e^{±iφ} (K_c ± i K_s)/2: Hill's
system of every free coordinate over a band (:func:`zero_state_hill`,
:mod:`dynamics.hill_band`). About a harmonic-balance orbit the tangent holds the condensed
stretching at every instant; as the plate's Floquet multipliers are
(:mod:`fem.plate_floquet`), it is taken on a basis of the plate's modes
(:func:`orbit_hill`), the modes left out entering by their residual flexibility.
"""
from __future__ import annotations

import numpy as np

from dynamics.drive import Ports
from dynamics.hill import HillSystem, fourier_stiffness, sample_times
from dynamics.hill_band import BandHill

from .units import NM_PER_UM


def zero_state_hill(plate, harmonics: int = 4, tolerance: float = 1e-9) -> BandHill:
    """Hill's system of a :class:`fem.vonkarman.VonKarmanPlate` about w = 0 with the even
    sidebands |n| ≤ ``harmonics`` (on the modal model of `coarse`, 4 is within 6e-8 of 8
    at δ′ = 0.015 and within 8e-4 at δ′ = 0.1: a stronger pump wants more)."""
    ops, mod = plate.operators, plate.modulation
    k2 = mod.delta_prime * np.exp(1j * mod.phase_rad) * (ops.k_cos + 1j * ops.k_sin) / 2
    coefficients = {0: ops.k0.astype(complex)}
    if mod.delta_prime:
        coefficients.update({2: k2.tocsr(), -2: k2.conj().tocsr()})
    kept = tuple(range(-(harmonics // 2) * 2, harmonics + 1, 2))
    return BandHill(ops.mass, ops.damping, coefficients, mod.gamma_rad_per_us / 2, kept,
                    tolerance)


def plate_ports(plate) -> Ports:
    """A point force (nN) at each region centroid and w there in nm
    (:class:`dynamics.drive.Ports`, as :meth:`fem.modal.ModalModel.ports`)."""
    probe = plate.operators.probe.toarray()
    return Ports(probe.T, probe * NM_PER_UM, "nN", "nm", "centroid")


def static_compliance(plate, drive_shape: str = "centroid") -> np.ndarray:
    """G_ji(0) = r_j K0⁻¹ b_i (nm/nN, N × N) of the full plate: w at centroid j under a unit
    static force at centroid i (``centroid``) or spread over region i (``region``). Its
    diagonal is the dB reference of every plate model's transmission, and what a modal
    model misses of it its residual flexibility (34 modes give 87 nm/nN at a centroid of
    `paper` against the plate's 162)."""
    from scipy.sparse.linalg import spsolve

    ports = plate_ports(plate)
    loads = ports.loads
    if drive_shape == "region":
        from .loads import region_loads

        loads = region_loads(plate.ops)
    x = spsolve(plate.operators.k0.tocsc(), loads)
    return ports.readout @ x.reshape(loads.shape)


def plate_of(model):
    """The full plate of a :class:`fem.modal.ModalModel` (same mesh, device, Q, pump)."""
    return model.sim.plate


def residual_flexibility(plate, ports, stiffness: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(the full ``plate``'s static compliance G(0), N × N; what a modal basis of linear
    ``stiffness`` Φᵀ K0 Φ and modal ``ports`` misses of it): the modes left out respond
    quasi-statically near the doublet, so adding the residual at the drive frequency is
    the basis' response corrected for them."""
    full = static_compliance(plate, ports.drive_shape)
    return full, full - ports.readout @ np.linalg.solve(stiffness, ports.loads)


def orbit_hill(orbit, phi: np.ndarray, harmonics: int = 8) -> HillSystem:
    """Hill's system of the full plate about a :class:`fem.harmonic_balance.HarmonicOrbit`
    on the span of ``phi`` (M-orthonormal free-coordinate modes): the exact condensed
    tangent along the orbit (:func:`fem.plate_floquet.projected_tangents`) sampled over
    its period T = 4π/Γ, its Fourier coefficients up to 2·``harmonics``, even sidebands."""
    from .plate_floquet import projected_tangents

    p = orbit.problem
    period, order = p.basis.period, HillSystem.stiffness_order(harmonics)
    ts = sample_times(period, order)
    stiffness = fourier_stiffness(projected_tangents(orbit, phi, ts), ts, period, order)
    damping = phi.T @ (p.plate.operators.damping @ phi)
    return HillSystem.of_stiffness(np.eye(phi.shape[1]), damping, stiffness, harmonics)
