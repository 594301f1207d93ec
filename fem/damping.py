"""The plate's damping, described once: Rayleigh, C = α_dM M + β_dK K_lin(0).

Every model reads the damping from here: the full plate forms C, the modal model
projects it, and the discrete model's ε (eq:trimereomwithalpha) is the rate of the
pumped mode in units of ω0. A mode of frequency ω decays at the rate
α_dM + β_dK ω² (its 2ζω), so its quality factor is ω / (α_dM + β_dK ω²).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RayleighDamping:
    """C = α_dM M + β_dK K_lin(0).

    Parameters
    ----------
    mass_per_us
        α_dM (1/µs).
    stiffness_us
        β_dK (µs).
    """

    mass_per_us: float = 0.0
    stiffness_us: float = 0.0

    def __post_init__(self):
        for name in ("mass_per_us", "stiffness_us"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be finite and ≥ 0, got {v}")

    @classmethod
    def from_q(cls, q_factor: float, omega1_rad_per_us: float, stiffness_us: float = 0.0
               ) -> "RayleighDamping":
        """The run configuration's damping: α_dM = ω1/Q (Q of the mass part at the
        pumped frequency ω1) and β_dK as given."""
        if not q_factor > 0:
            raise ValueError(f"q_factor must be positive, got {q_factor}")
        return cls(float(omega1_rad_per_us) / float(q_factor), float(stiffness_us))

    def rate_at(self, omega_rad_per_us: float) -> float:
        """α_dM + β_dK ω² (1/µs): the modal damping 2ζω of a mode of frequency ω."""
        return float(self.mass_per_us + self.stiffness_us * omega_rad_per_us ** 2)

    def q_at(self, omega_rad_per_us: float) -> float:
        """ω / (α_dM + β_dK ω²): the quality factor of a mode of frequency ω."""
        rate = self.rate_at(omega_rad_per_us)
        return float(omega_rad_per_us / rate) if rate > 0 else float("inf")

    def epsilon(self, omega_rad_per_us: float, omega0_rad_per_us: float) -> float:
        """The discrete model's ε of a mode of frequency ω: its rate in units of ω0."""
        return self.rate_at(omega_rad_per_us) / float(omega0_rad_per_us)

    @property
    def mass_proportional(self) -> float | None:
        """α_dM where C = α_dM M (no stiffness part), else None (the model protocol's
        ``mass_damping``)."""
        return self.mass_per_us if self.stiffness_us == 0 else None

    def matrix(self, mass, stiffness):
        """α_dM M + β_dK K for the given mass and stiffness (sparse or dense)."""
        return self.mass_per_us * mass + self.stiffness_us * stiffness
