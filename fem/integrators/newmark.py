"""Newmark's method (β, γ); β = ¼, γ = ½ is the trapezoidal (average-acceleration) rule."""
from dataclasses import dataclass

from .base import Integrator


@dataclass(frozen=True)
class Newmark(Integrator):
    beta: float = 0.25
    gamma: float = 0.5

    def __post_init__(self):
        if not (0 < self.beta <= 0.5 and 0 <= self.gamma <= 1):
            raise ValueError(f"Newmark needs 0 < β ≤ ½ and 0 ≤ γ ≤ 1 (got β={self.beta}, γ={self.gamma})")

    @property
    def order(self) -> int:
        return 2 if abs(self.gamma - 0.5) < 1e-14 else 1

    def coefficients(self):
        return 0.0, 0.0, self.beta, self.gamma
