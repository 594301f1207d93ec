"""The space-time symmetry of a ring of N pumped resonators, one home for the discrete
ring (``reduced.model``) and the plate (``fem.vonkarman``, ``fem.eigen``).

Resonator j is pumped with the phase β_j = 2πj/N (eq:betas). A travelling mode of the
ring's doublet m has amplitudes A_j ∝ e^{−2πimj/N}; the pump term A_j* e^{iβ_j} turns
it into e^{2πi(m+1)j/N}, so the modulation couples a doublet to itself only when
2m + 1 ≡ 0 (mod N): m = (N − 1)/2, which exists for odd N only. Its amplified
(counter-clockwise) member steps in phase by −2πm/N from resonator j to j+1 (−2π/3 for
the trimer, −4π/5 for N = 5).
"""
from __future__ import annotations

import numpy as np


def pump_phases(n: int) -> np.ndarray:
    """β_j = 2πj/N, j = 0 … N−1 (eq:betas)."""
    return 2 * np.pi * np.arange(n) / n


def pumped_doublet(n: int) -> int:
    """m = (N − 1)/2, the doublet the modulation pumps; ValueError for even N, where no
    doublet is coupled to itself (2m + 1 ≡ 0 mod N has no solution)."""
    if n < 3 or n % 2 == 0:
        raise ValueError(f"a ring of N = {n} has no doublet that the modulation "
                         "2πj/N pumps by itself (2m + 1 ≡ 0 mod N needs an odd N ≥ 3)")
    return (n - 1) // 2


def phase_step(n: int) -> float:
    """−2πm/N: the amplified travelling mode's phase step from resonator j to j+1."""
    return -2 * np.pi * pumped_doublet(n) / n


def third_harmonic_label(n: int) -> int:
    """The C_N label of what the chiral state drives at 3ω: |1 − m| = (N − 3)/2.

    The cubic route (A_j³ ∝ e^{−2πi·3mj/N}) and the pump's (A_j e^{iβ_j} at Γ + ω,
    e^{2πi(1 − m)j/N}) land in the same class, since 2m + 1 ≡ 0: label 0 (the fully
    symmetric singlets) for the trimer, the doublets m = 1 for N = 5, m = 2 for N = 7."""
    return pumped_doublet(n) - 1
