"""Newmark's method (β, γ); β = ¼, γ = ½ is the trapezoidal (average-acceleration) rule."""
from dataclasses import dataclass

from .base import Integrator


@dataclass(frozen=True)
class Newmark(Integrator):
    """Newmark with parameters ``beta`` and ``gamma`` (α_m = α_f = 0)."""

    beta: float = 0.25
    gamma: float = 0.5

    def __post_init__(self):
        if not (0 < self.beta <= 0.5 and 0 <= self.gamma <= 1):
            raise ValueError(f"Newmark needs 0 < β ≤ ½ and 0 ≤ γ ≤ 1 (got β={self.beta}, γ={self.gamma})")

    @classmethod
    def from_settings(cls, beta: float = 0.25, gamma: float = 0.5, **_) -> "Newmark":
        """From the run settings (uses β and γ)."""
        return cls(beta, gamma)

    @property
    def order(self) -> int:
        """2 for γ = ½, else 1."""
        return 2 if abs(self.gamma - 0.5) < 1e-14 else 1

    def coefficients(self):
        """(0, 0, β, γ)."""
        return 0.0, 0.0, self.beta, self.gamma
