"""Tangents of models whose auxiliary unknowns are condensed out.

A model that eliminates unknowns u by their equilibrium (the plate's quasi-static
in-plane field) has the exact tangent K = K_ww − K_wu K_uu⁻¹ K_uw: dense as a matrix,
but its sparse blocks give it exactly. Solving (S + a K) x = b, S the step's inertia and
damping, is then the sparse bordered system

    [ S + a K_ww   a K_wu ] [x]   [b]
    [ a K_uw       a K_uu ] [z] = [0],

whose x part is the condensed solution (K_uu SPD, so the bordered matrix is SPD whenever
S + a K is).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from scipy import sparse


@dataclass(frozen=True)
class CondensedTangent:
    """K = K_ww − K_wu K_uu⁻¹ K_uw, kept as its sparse blocks."""

    ww: sparse.spmatrix
    wu: sparse.spmatrix
    uu: sparse.spmatrix

    def solver(self, shift, scale: float, factorized):
        """A solver of ``shift`` + ``scale`` K through the bordered system."""
        from scipy import sparse    # a command line that only parses its flags pays no scipy

        n = self.ww.shape[0]
        block = sparse.bmat([[shift + scale * self.ww, scale * self.wu],
                             [scale * self.wu.T, scale * self.uu]], format="csr")
        solve = factorized(block).solve

        def condensed(b):
            full = np.zeros((block.shape[0],) + np.shape(b)[1:])
            full[:n] = b
            return solve(full)[:n]
        return condensed
