"""The plate's parametric operators, declared once: in free coordinates y (w = T y),

    M ÿ + C ẏ + [K0 + δ′ (cos Γt K_c − sin Γt K_s)] y + f_nl(y) = 0,

K_c = Σ_j cos(2πj/N) ΔK_j and K_s = Σ_j sin(2πj/N) ΔK_j from the stiffness ΔK_j of unit
prestress change in region j (eq:stressmod). :class:`fem.vonkarman.VonKarmanPlate` builds
them from the whole physical description and the stretching f_nl beside them; the modal
model, the harmonic balance, the Floquet analyses and the a-priori reduction read them
here (``plate.operators``), and their caches are keyed by :attr:`ParametricOperators.key`.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass

from scipy import sparse

from .damping import RayleighDamping


@dataclass(frozen=True)
class ParametricOperators:
    """The linear parametric operators of one plate (free coordinates).

    Attributes
    ----------
    description
        What they were built from: the mesh's content key, the material, the prestress
        (with its region factors), the prestress model, the damping (JSON-ready).
    mass, damping
        M and C = α_dM M + β_dK K0 (:attr:`rayleigh`).
    rayleigh
        The damping description (ε of any mode follows from it).
    k0
        K0 = K_b + Σ_j N0_j (G_j + s G̃_j): bending and the static prestress.
    k_cos, k_sin
        The modulation's two matrices (per unit δ′).
    region_stiffness
        ΔK_j, the stiffness of unit prestress factor in region j (per unit δ′).
    clamp
        T: full dofs = T · free coordinates (what the clamp removes).
    probe
        w at the region centroids (µm) of a free-coordinate state, one row per region.
    """

    description: dict
    mass: sparse.csr_matrix
    damping: sparse.csr_matrix
    rayleigh: RayleighDamping
    k0: sparse.csr_matrix
    k_cos: sparse.csr_matrix
    k_sin: sparse.csr_matrix
    region_stiffness: tuple
    clamp: sparse.csr_matrix
    probe: sparse.csr_matrix

    @property
    def n_regions(self) -> int:
        """Number of resonators (regions)."""
        return len(self.region_stiffness)

    @property
    def key(self) -> str:
        """A hash of :attr:`description`: equal for equal plates, whatever run built them."""
        return self.key_of(*self.description)

    def key_of(self, *names: str) -> str:
        """A hash of the entries ``names`` of :attr:`description` (a cache of what does
        not depend on the others: the modes do not depend on the damping)."""
        return description_key(self.description, *names)


def description_key(description: dict, *names: str) -> str:
    """A hash of the entries ``names`` of a plate's description
    (:attr:`ParametricOperators.description`, :func:`fem.vonkarman.plate_description`)."""
    text = json.dumps({k: description[k] for k in names}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]
