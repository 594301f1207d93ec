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

import itertools

import numpy as np
from skfem import ElementTriArgyris
from skfem.element.discrete_field import DiscreteField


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

    _memo = None          # (mapping, X, tind, monomials, V of its cells) of the basis being built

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
        """The global basis function ``i``, evaluated in element-local scaled monomials.

        scikit-fem's ``ElementGlobal.gbasis`` evaluates all 21 monomials and their first
        and second derivatives again for each of the 21 basis functions; a basis asks
        for the functions one after another at the same points, so the monomials are
        evaluated once for all of them (kept until the last function) and combined in
        scikit-fem's own order: the same arrays bit for bit, ~4× faster on `coarse`.
        """
        if self.V is None:
            self._pbasis_init(self.maxdeg, self.dim, self.derivatives, self.tensorial_basis)
            self.V = np.linalg.inv(self._eval_dofs(mapping.mesh))
        memo = self._memo
        # the same objects (kept alive by the memo, so never a reused id): the same points
        if memo is None or memo[0] is not mapping or memo[1] is not X or memo[2] is not tind:
            cells = np.arange(mapping.mesh.t.shape[1]) if tind is None else tind
            memo = self._memo = (mapping, X, tind, self._monomials(mapping, X, cells),
                                 self.V[cells])
        monomials, v = memo[3], memo[4]
        shape = monomials[()][0].shape
        u = [np.zeros((self.dim,) * k + shape) for k in range(self.derivatives + 1)]
        n = len(monomials[()])
        for k in range(self.derivatives + 1):
            diffs = list(itertools.product(*((list(range(self.dim)),) * k)))
            for itr in range(n):
                for diff in diffs:
                    u[k][diff] += v[:, itr, i][:, None] * monomials[diff][itr]
        if i == n - 1:
            self._memo = None
        hod = {f"grad{k + 3}": u[k + 3] for k in range(self.derivatives - 2)}
        return (DiscreteField(value=u[0], grad=u[1], hess=u[2], **hod),)

    def _monomials(self, mapping, X, cells):
        """Every monomial and derivative the basis combines, at the mapped points of
        ``cells``."""
        center, scale = self._frame(mapping.mesh, cells)
        tail = X.shape[1:] if X.ndim == 2 else X.shape[2:]
        x = mapping.F(X, tind=cells)
        return {diff: [f(*x) for f in funcs]
                for diff, funcs in self._local(center, scale, tail).items()}
