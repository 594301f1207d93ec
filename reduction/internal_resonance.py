"""A-priori parameters of the plate's 1:3 internal resonance (docs/transient.md): the
fully symmetric (A1) singlets near 3ω1 that the third harmonic of the chiral state drives.

For each such mode φ_z (a singlet whose centroid values are equal) within ``window`` of
3ω1, in the discrete model's units (τ = ω0 t; x_j measured as centroid displacement in
nm, like α of :func:`fem.modal.discrete_parameters`, and z scaled to the same mass):

* ``omega_ratio`` Ω_z/ω0 and ``over_3omega1`` Ω_z/(3ω1), ``epsilon`` its damping rate
  α_dM + β_dK Ω_z² in units of ω0 (:mod:`fem.damping`; the trimer's ε with mass damping);
* ``forcing``: the chiral state x_j = r cos(ωτ − 2πj/3) forces the z equation by
  ``forcing`` · r³ cos 3ωτ (the 3ω cosine coefficient of ∂U_nl/∂z/ω0² at z = 0, r = 1,
  signed: it sets how the cubic path to 3ω adds to the pump's);
* ``tuning``: its stiffness grows with the chiral amplitude, Ω_z,eff² = Ω_z² + ``tuning`` · r²
  (the period mean of ∂²U_nl/∂z²/ω0² at r = 1), so Ω_z,eff/(3ω1) at the δ′ = 0.1 amplitude
  says how close the resonance is;
* ``centroid_weight``: z's displacement at each centroid (nm) per unit z, z having the
  resonator coordinates' mass (so one energy gives all the equations);
* ``pump_own_per_delta_prime``, ``pump_neighbour_per_delta_prime``: the modulated
  stiffness of region j between φ_z and ψ_j (own) and ψ_k, k ≠ j, per unit δ′ (over ω0²).
  The pump at 2ω moves the chiral state's ω motion to 3ω on the singlet through it:
  on `paper` this linear, pump-mediated path carries most of the resonance's effect
  (docs/modal.md).

The exact stretching quartic restricted to (ψ_0, ψ_1, ψ_2, φ_z) gives all of them.
"""
from __future__ import annotations

import numpy as np

from dynamics.ring import third_harmonic_label
from fem.eigen import eigen_study
from fem.modal import DEFAULT_MODES
from fem.modal_operators import modal_operators
from fem.units import NM_PER_UM


def a1_singlets(sim, n_modes: int = DEFAULT_MODES, window: float = 0.05) -> list[int]:
    """Indices (into the lowest ``n_modes`` modes) of the A1 singlets within ``window`` of
    3ω1; none on a ring whose chiral state drives doublets at 3ω (N ≥ 5,
    :func:`internal_resonance`)."""
    n = sim.trimesh.n_regions
    if third_harmonic_label(n) != 0:
        return []
    w = eigen_study(sim.trimesh, n=n_modes, material=sim.material,
                    prestress=sim.modes.prestress, operators=sim.ops).omega_rad_per_us
    probe = modal_operators(sim, n_modes).probe
    out = []
    for i in range(n, n_modes):
        near = [abs(w[j] - w[i]) / w[i] for j in (i - 1, i + 1) if 0 <= j < n_modes]
        c = probe[:, i]
        a1 = np.ptp(c) < 1e-6 * np.abs(c).max() and np.abs(c).max() > 0
        if a1 and min(near) > 1e-6 and abs(w[i] / (3 * sim.omega1) - 1) < window:
            out.append(i)
    return out


def internal_resonance(sim, psi_nm: np.ndarray, omega: float, n_modes: int = DEFAULT_MODES,
                       window: float = 0.05) -> list[dict]:
    """One entry per A1 singlet near 3ω1 (see the module docstring). ``psi_nm``: the three
    localised resonator coordinates (free coordinates) scaled to centroid nm;
    ``omega`` = ω1/ω0. Computed on the lowest ``n_modes`` modes' Galerkin operators
    (:func:`fem.modal_operators.modal_operators`): ψ and φ_z lie in their span, so the
    quartic, stiffness and mass restricted to (ψ, φ_z) are exact there.

    Only the trimer has such singlets: on a ring of N ≥ 5 the chiral state's third
    harmonic lies in the doublets of label (N − 3)/2
    (:func:`dynamics.ring.third_harmonic_label`), which one coordinate z cannot carry, so
    the list is empty there and the extended prediction's resonance factor
    (reduction/resonance_factor.py), which takes every mode near 3ω1 whatever its label,
    carries the resonance alone."""
    w0 = sim.omega0
    rayleigh = sim.cfg.damping(sim.omega1)
    ops = modal_operators(sim, n_modes)
    stretch = ops.stretching()
    tau = np.linspace(0.0, 2 * np.pi / omega, 64, endpoint=False)
    x = np.cos(omega * tau[:, None] - 2 * np.pi * np.arange(3) / 3)     # chiral, r = 1
    entries = []
    c_psi = ops.mass_phi.T @ psi_nm                   # ψ in modal coordinates (in the span)
    # the resonators' mass in centroid-nm coordinates; z gets the same mass, so that one
    # energy gives every equation after division by it
    m_x = float(np.mean(np.diag(c_psi.T @ ops.gram @ c_psi)))
    for index in a1_singlets(sim, n_modes, window):
        c_z = np.eye(n_modes)[:, index] * np.sqrt(m_x)   # φ_z, M-orthonormal, scaled
        basis = np.column_stack([c_psi, c_z])
        q = np.column_stack([x, np.zeros(len(tau))])
        fz = np.array([c_z @ stretch.force(basis @ qi) for qi in q]) / (m_x * w0 ** 2)
        kzz = np.array([c_z @ stretch.jacobian(basis @ qi) @ c_z for qi in q]) / (m_x * w0 ** 2)
        # signed: the chiral state's cubic force on z is forcing · r³ cos 3ωτ exactly (a
        # pure cosine by the C3 symmetry), and its sign against the pump path (C) decides
        # whether the two ways to 3ω add or cancel (an |·| here halved the resonance)
        f3 = 2 * np.fft.rfft(fz)[3] / len(tau)
        forcing = float(f3.real)
        omega_z = float(np.sqrt(c_z @ ops.k0 @ c_z / m_x)) / w0
        # the pump's linear coupling: region j's modulated stiffness between φ_z and ψ_k,
        # per unit δ′ (own k = j, neighbour k ≠ j); it moves the chiral state's ω motion
        # to 3ω on the singlet (pump at 2ω) — the larger part of the resonance
        ck = np.array([[c_z @ ops.region_stiffness[j] @ c_psi[:, k] for k in range(3)]
                       for j in range(3)]) / (m_x * w0 ** 2)
        entry = {"mode": index, "omega_ratio": omega_z, "over_3omega1": omega_z / (3 * omega),
                 "pump_own_per_delta_prime": float(np.mean(np.diag(ck))),
                 "pump_neighbour_per_delta_prime": float(np.mean(ck[~np.eye(3, dtype=bool)])),
                 "epsilon": rayleigh.epsilon(omega_z * w0, w0),
                 "forcing": float(forcing), "tuning": float(kzz.mean()),
                 "centroid_weight": float((ops.probe @ c_z)[0] * NM_PER_UM),
                 "units": "τ = ω0 t; x_j in nm of centroid displacement, z of the same mass"}
        entries.append(entry)
    return entries
