"""The Argyris triangle with a well-conditioned local power basis.

scikit-fem's ``ElementTriArgyris`` builds each element's basis by inverting a
Vandermonde matrix of monomials x^i y^j in *global* coordinates. For an element
of size h at distance R from the origin that matrix has a condition number of
about (R/h)^5: at the hole's re-entrant corners (h ≈ 2 nm, R ≈ 1.7 µm) it loses
every digit, breaking C¹ continuity by round-off (seen as a spurious split of the
degenerate pair). This element uses monomials of ξ = (x − x_c)/s instead, with
x_c the element's centroid and s its largest edge, so the Vandermonde matrix
is O(1)-conditioned on every element. The function space and dofs are the same.
"""
from __future__ import annotations

import numpy as np
from skfem import ElementTriArgyris


class _LocalMonomial:
    """A monomial (or its derivative) of ξ = (x − x_c)/s, differentiated in x."""

    __slots__ = ("f", "xc", "yc", "inv_s", "factor")

    def __init__(self, f, xc, yc, inv_s, order):
        # d/dx of a function of ξ = (x − x_c)/s brings a factor 1/s per derivative
        self.f, self.xc, self.yc, self.inv_s, self.factor = f, xc, yc, inv_s, inv_s ** order

    def __call__(self, x, y):
        return self.f((x - self.xc) * self.inv_s, (y - self.yc) * self.inv_s) * self.factor


class ElementTriArgyrisLocal(ElementTriArgyris):
    """Argyris element (21 dofs, C¹, quintic) evaluated in element-local scaled monomials."""

    def _frame(self, mesh, tind=None):
        p = mesh.p[:, mesh.t]                       # (2, 3, nelems)
        center = p.mean(axis=1)
        edges = p - np.roll(p, 1, axis=1)
        scale = np.linalg.norm(edges, axis=0).max(axis=0)
        if tind is not None:
            center, scale = center[:, tind], scale[tind]
        return center, scale

    def _local(self, center, scale, shape_tail=()):
        """Power basis with monomials of local coordinates, broadcast to ``shape_tail``."""
        idx = (slice(None),) + (None,) * len(shape_tail)
        xc, yc, s = center[0][idx], center[1][idx], scale[idx]
        return {diff: [_LocalMonomial(f, xc, yc, 1.0 / s, len(diff)) for f in funcs]
                for diff, funcs in self._pbasis.items()}

    def _eval_dofs(self, mesh, tind=None):
        center, scale = self._frame(mesh, tind)
        pbasis, self._pbasis = self._pbasis, self._local(center, scale)
        try:
            return super()._eval_dofs(mesh, tind)
        finally:
            self._pbasis = pbasis

    def gbasis(self, mapping, X, i, tind=None):
        """The global basis, evaluated in element-local scaled monomials."""
        if self.V is None:
            self._pbasis_init(self.maxdeg, self.dim, self.derivatives, self.tensorial_basis)
            self.V = np.linalg.inv(self._eval_dofs(mapping.mesh))
        if tind is None:
            tind = np.arange(mapping.mesh.t.shape[1])
        center, scale = self._frame(mapping.mesh, tind)
        tail = X.shape[1:] if X.ndim == 2 else X.shape[2:]
        pbasis, self._pbasis = self._pbasis, self._local(center, scale, tail)
        try:
            return super().gbasis(mapping, X, i, tind)
        finally:
            self._pbasis = pbasis
