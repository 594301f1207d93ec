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
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        if not -1 < self.poisson_ratio < 0.5:
            raise ValueError(f"poisson_ratio must lie in (-1, 0.5), got {self.poisson_ratio}")

    @property
    def thickness_um(self) -> float:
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
        return asdict(self)


@dataclass(frozen=True)
class Prestress:
    """Isotropic in-plane prestress σ_j = σ0 · factor_j in region j.

    Parameters
    ----------
    sigma0_pa
        Base prestress σ0 (Pa).
    region_factors
        Multipliers of σ0 in regions 0, 1, 2 (all 1 for the static study).
    """

    sigma0_pa: float = 1e7
    region_factors: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def __post_init__(self):
        if not self.sigma0_pa > 0:
            raise ValueError(f"sigma0_pa must be positive, got {self.sigma0_pa}")
        if len(self.region_factors) != 3:
            raise ValueError("region_factors needs one value per region (3)")

    def resultants(self, material: Material) -> np.ndarray:
        """Tension N0_j = σ_j h of each region, nN/µm."""
        return (self.sigma0_pa * PA_TO_INTERNAL * material.thickness_um
                * np.asarray(self.region_factors, float))

    def modulated(self, delta_prime: float, phase: float) -> "Prestress":
        """σ_j = σ0 [1 + δ′ cos(phase + 2πj/3)] (eq:stressmod at Γt = phase)."""
        f = tuple(1 + delta_prime * np.cos(phase + 2 * np.pi * j / 3) for j in range(3))
        return Prestress(self.sigma0_pa, f)

    def to_dict(self) -> dict:
        return asdict(self)


def boundary_layer_width_um(material: Material = Material(), prestress: Prestress = Prestress()) -> float:
    """√(D/N0): width of the clamped-edge bending boundary layer (µm)."""
    return float(np.sqrt(material.bending_stiffness / prestress.resultants(material)[0]))
