"""The plate's parametric operators on its lowest modes: the modal model as a cached
artifact.

Galerkin on Φ, the lowest n M-orthonormal modes (free coordinates), turns the plate's
declared operators (:class:`fem.parametric.ParametricOperators`) into n × n matrices and
its stretching into the quartic A (:class:`fem.quartic.StretchingQuartic`). They are
stored on disk per plate description and n, so that a modal command on a cached plate
loads them and never builds the von Kármán plate (2.9 s on `paper`) or its eigen study.
The damping is not stored: C = α_dM ΦᵀMΦ + β_dK ΦᵀK0Φ follows from the run's
:class:`fem.damping.RayleighDamping` (the cache does not depend on Q).
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass

import numpy as np

from .eigen import eigen_study
from .operators import cached
from .parametric import description_key
from .quartic import StretchingQuartic

MODAL_DESCRIPTION = ("mesh", "material", "prestress", "prestress_model", "nonlinear_order")
"""What the modal operators depend on (not the damping, not the pump)."""


@dataclass(frozen=True)
class ModalOperators:
    """The plate's operators projected on the basis ``phi`` (n columns, free coordinates).

    Attributes
    ----------
    phi
        Φ: the lowest n modes, M-orthonormal (ndof × n).
    mass_phi
        MΦ (ndof × n): the projection q = (MΦ)ᵀ y of a free-coordinate state.
    gram
        ΦᵀMΦ (the identity to round-off).
    k0, k_cos, k_sin
        ΦᵀK0Φ = Ω² and the modulation's two matrices per unit δ′ (eq:stressmod).
    region_stiffness
        ΦᵀΔK_jΦ for each region j (N × n × n), per unit δ′.
    probe
        w at the region centroids (µm) per unit modal coordinate (N × n).
    quartic
        A of the stretching energy on Φ (:class:`fem.quartic.StretchingQuartic`).
    """

    phi: np.ndarray
    mass_phi: np.ndarray
    gram: np.ndarray
    k0: np.ndarray
    k_cos: np.ndarray
    k_sin: np.ndarray
    region_stiffness: np.ndarray
    probe: np.ndarray
    quartic: np.ndarray

    @property
    def n(self) -> int:
        """Number of modes."""
        return self.phi.shape[1]

    def stretching(self) -> StretchingQuartic:
        """The stretching energy's quartic on Φ."""
        return StretchingQuartic(None, self.phi, self.quartic)

    @classmethod
    def project(cls, operators, plate, phi: np.ndarray) -> "ModalOperators":
        """Galerkin projection of ``operators`` (a plate's
        :class:`~fem.parametric.ParametricOperators`) and of ``plate``'s stretching on Φ."""
        mphi = operators.mass @ phi

        def galerkin(k):
            return phi.T @ (k @ phi)
        return cls(phi, mphi, phi.T @ mphi, galerkin(operators.k0), galerkin(operators.k_cos),
                   galerkin(operators.k_sin),
                   np.array([galerkin(k) for k in operators.region_stiffness]),
                   np.asarray(operators.probe @ phi), StretchingQuartic.build(plate, phi))


def free_mode_basis(sim, n_modes: int) -> np.ndarray:
    """The lowest ``n_modes`` modes of a run's plate (a :class:`fem.simulation.Simulation`),
    M-orthonormal in free coordinates, without the quartic: a basis for Floquet multipliers
    (:func:`fem.plate_floquet.floquet_multipliers`), an eigen study only."""
    modes = sim.modes
    if n_modes > modes.modes.shape[1]:
        modes = eigen_study(sim.trimesh, n=n_modes, material=sim.material,
                            prestress=sim.modes.prestress, operators=sim.ops)
    return sim.free_modes(n_modes, modes)


def modal_operators(sim, n_modes: int, use_cache: bool = True) -> ModalOperators:
    """The :class:`ModalOperators` of a run's plate on its lowest ``n_modes`` modes,
    memoised on disk per plate description (:data:`MODAL_DESCRIPTION`) and n; built on a
    miss (A costs one in-plane solve per mode pair: ~n²/2)."""
    key = json.dumps([description_key(sim.description, *MODAL_DESCRIPTION), n_modes])
    tag = "modalops-" + hashlib.sha256(key.encode()).hexdigest()[:12]

    def build():
        ops = ModalOperators.project(sim.plate.operators, sim.plate,
                                     free_mode_basis(sim, n_modes))
        return {}, {f: getattr(ops, f) for f in ModalOperators.__dataclass_fields__}
    _, dense, _ = cached(sim.trimesh, tag, build, use_cache)
    return ModalOperators(**{f: dense[f] for f in ModalOperators.__dataclass_fields__})
