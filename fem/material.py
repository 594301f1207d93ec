"""Plate material and in-plane prestress (paper: Table ``tab:parameters``).

Inputs are in SI (as the paper's table); properties are in the internal
µm-µs-pg system of :mod:`fem.units`.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .units import KG_PER_M3_TO_INTERNAL, PA_TO_INTERNAL


@dataclass(frozen=True)
class Material:
    """Isotropic linear-elastic thin plate (graphene-like defaults).

    Parameters
    ----------
    thickness_nm, youngs_modulus_pa, poisson_ratio, density_kg_per_m3
        Plate thickness, Young's modulus, Poisson ratio, mass density.
    """

    thickness_nm: float = 0.345
    youngs_modulus_pa: float = 1e12
    poisson_ratio: float = 0.456
    density_kg_per_m3: float = 1800.0

    def __post_init__(self):
        for name in ("thickness_nm", "youngs_modulus_pa", "density_kg_per_m3"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be positive and finite, got {v}")
        if not -1 < self.poisson_ratio < 0.5:
            raise ValueError(f"poisson_ratio must lie in (-1, 0.5), got {self.poisson_ratio}")

    @property
    def thickness_um(self) -> float:
        """h in µm."""
        return self.thickness_nm * 1e-3

    @property
    def youngs_modulus(self) -> float:
        """E in nN/µm²."""
        return self.youngs_modulus_pa * PA_TO_INTERNAL

    @property
    def areal_density(self) -> float:
        """ρh in pg/µm²."""
        return self.density_kg_per_m3 * KG_PER_M3_TO_INTERNAL * self.thickness_um

    @property
    def bending_stiffness(self) -> float:
        """D = E h³ / (12 (1 − ν²)) in nN·µm (fJ)."""
        nu = self.poisson_ratio
        return self.youngs_modulus * self.thickness_um ** 3 / (12 * (1 - nu ** 2))

    @property
    def membrane_stiffness(self) -> float:
        """E h / (1 − ν²) in nN/µm, the plane-stress membrane modulus."""
        return self.youngs_modulus * self.thickness_um / (1 - self.poisson_ratio ** 2)

    def to_dict(self) -> dict:
        """The four inputs (SI)."""
        return asdict(self)


MATERIALS = {
    # the paper's Table tab:parameters
    "graphene": Material(),
    # stoichiometric LPCVD silicon nitride, a 50 nm membrane (docs/devices.md: sources)
    "sin": Material(thickness_nm=50.0, youngs_modulus_pa=250e9, poisson_ratio=0.23,
                    density_kg_per_m3=3000.0),
    # a MoS2 monolayer: E of Bertolazzi et al. (2011) at its 0.65 nm thickness
    "mos2": Material(thickness_nm=0.65, youngs_modulus_pa=270e9, poisson_ratio=0.25,
                     density_kg_per_m3=5060.0),
}
"""Material presets by name: a run's ``material`` may name one (a new preset is one entry;
docs/devices.md gives each one's sources)."""


def material_preset(name: str) -> Material:
    """The preset ``name`` of :data:`MATERIALS`; ValueError naming the presets otherwise."""
    if name not in MATERIALS:
        raise ValueError(f"unknown material preset '{name}' (one of {', '.join(MATERIALS)})")
    return MATERIALS[name]


@dataclass(frozen=True)
class Prestress:
    """Isotropic in-plane prestress σ_j = σ0 · factor_j in region j.

    Parameters
    ----------
    sigma0_pa
        Base prestress σ0 (Pa).
    region_factors
        Multipliers of σ0 per region (empty: uniform, the static study).
    """

    sigma0_pa: float = 1e7
    region_factors: tuple[float, ...] = ()

    def __post_init__(self):
        if not (np.isfinite(self.sigma0_pa) and self.sigma0_pa > 0):
            raise ValueError(f"sigma0_pa must be positive, got {self.sigma0_pa}")

    def base_tension(self, material: Material) -> float:
        """N0 = σ0 h, nN/µm."""
        return float(self.sigma0_pa * PA_TO_INTERNAL * material.thickness_um)

    def resultants(self, material: Material, n_regions: int) -> np.ndarray:
        """Tension N0_j = σ_j h of each of ``n_regions`` regions, nN/µm."""
        factors = np.ones(n_regions) if not self.region_factors else \
            np.asarray(self.region_factors, float)
        if factors.shape != (n_regions,):
            raise ValueError(f"region_factors needs one value per region ({n_regions})")
        return self.base_tension(material) * factors

    def to_dict(self) -> dict:
        """σ0 and the region factors."""
        return asdict(self)


def boundary_layer_width_um(material: Material = Material(), prestress: Prestress = Prestress()) -> float:
    """√(D/N0): width of the clamped-edge bending boundary layer (µm)."""
    return float(np.sqrt(material.bending_stiffness / prestress.base_tension(material)))
