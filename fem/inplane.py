"""In-plane (membrane) displacement u: P2 Lagrange, u = 0 on the clamped edges.

In-plane waves are ~300× faster than the flexural modes here, so the in-plane field
is condensed by quasi-static equilibrium (see :mod:`fem.vonkarman`): for a given w
and prestress, u solves the linear problem K_uu u = −load. K_uu is constant and
factorised once. The strains at the quadrature points come from sparse maps
on the *same* quadrature as the flexural field.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse

from .pointwise import field_at_points, point_weights


@dataclass
class InPlaneOperators:
    """ε_xx, ε_yy, γ_xy = ∂u_x/∂y + ∂u_y/∂x at the points, on the free (unclamped) u dofs."""

    exx: sparse.csr_matrix
    eyy: sparse.csr_matrix
    gxy: sparse.csr_matrix
    free: np.ndarray
    n_dofs: int

    def strains(self, u: np.ndarray):
        """(ε_xx, ε_yy, γ_xy) at the points for in-plane dofs ``u``."""
        return self.exx @ u, self.eyy @ u, self.gxy @ u

    def load(self, dx, n11, n22, n12) -> np.ndarray:
        """∫ N : ∇δu for pointwise resultants (the in-plane internal force)."""
        return self.exx.T @ (dx * n11) + self.eyy.T @ (dx * n22) + self.gxy.T @ (dx * n12)

    def stiffness(self, dx, membrane_modulus: float, nu: float) -> sparse.csc_matrix:
        """K_uu = ∫ ε(δu) : (Eh/(1 − ν²)) [(1 − ν) ε + ν tr ε I]."""
        a, b, c = self.exx, self.eyy, self.gxy
        d = sparse.diags(dx * membrane_modulus)
        k = (a.T @ d @ a + b.T @ d @ b + nu * (a.T @ d @ b + b.T @ d @ a)
             + 0.5 * (1 - nu) * c.T @ d @ c)
        return k.tocsc()


def inplane_operators(mesh, clamped_facets, intorder: int, quadrature=None
                      ) -> tuple[InPlaneOperators, np.ndarray]:
    """Strain maps for vector P2 on ``mesh`` with u = 0 on ``clamped_facets``, and the point weights."""
    from skfem import Basis, ElementTriP2, ElementVector

    basis = Basis(mesh, ElementVector(ElementTriP2()), intorder=intorder, quadrature=quadrature)
    exx = field_at_points(basis, lambda f: f.grad[0, 0])
    eyy = field_at_points(basis, lambda f: f.grad[1, 1])
    gxy = field_at_points(basis, lambda f: f.grad[0, 1] + f.grad[1, 0])
    fixed = basis.get_dofs(clamped_facets).all()
    free = np.setdiff1d(np.arange(basis.N), fixed)
    sel = lambda m: m[:, free].tocsr()  # noqa: E731
    return InPlaneOperators(sel(exx), sel(eyy), sel(gxy), free, basis.N), point_weights(basis)
