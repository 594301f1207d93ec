"""Solves with a sparse matrix changed by a low-rank term (the Woodbury identity)."""
from __future__ import annotations

import numpy as np


class LowRankUpdated:
    """Solve (S0 − B diag(d) Bᵀ) x = b from a solver of S0 (Woodbury identity).

    Parameters
    ----------
    solve0
        ``solve0(b)`` solves with S0 (one or several right-hand sides).
    basis
        B, dense (n, r).
    d
        The r weights of the change.
    """

    def __init__(self, solve0, basis: np.ndarray, d: np.ndarray):
        self.solve0, self.basis = solve0, basis
        self.z = np.column_stack([solve0(basis[:, k]) for k in range(basis.shape[1])])  # S0⁻¹B
        self.small = np.linalg.inv(np.diag(-1.0 / d) + basis.T @ self.z)

    def __call__(self, b: np.ndarray) -> np.ndarray:
        x = self.solve0(b)
        return x - self.z @ (self.small @ (self.basis.T @ x))
