"""Exact edge constraints for Argyris dofs: clamped (w = 0, ∂w/∂n = 0) or w = 0 only.

Along a straight edge with tangent t and normal n, w restricted to the edge is
a quintic fixed by w, w_t, w_tt at its two vertices, and ∂w/∂n is a quartic
fixed by w_n, w_nt at the vertices and the midpoint normal derivative. So

* clamping fixes, at every clamped vertex, w, w_t, w_tt, w_n, w_nt for each
  edge meeting there (the Hessian keeps only w_nn n⊗n on a straight edge, and
  vanishes at a corner, where two edge frames meet), plus every edge's
  normal-derivative dof;
* w = 0 alone (the membrane condition) fixes w, w_t, w_tt per edge and
  leaves the normal-derivative dofs free.

Fixing every second derivative over-stiffens; fixing fewer leaves the plate
unclamped between vertices. The constraints at a vertex are linear in its six
dofs (w, w_x, w_y, w_xx, w_xy, w_yy); their null space, per vertex, gives the
free coordinates, and the map x = T y from free coordinates to the full dof
vector is returned as a sparse matrix.
"""
from __future__ import annotations

import numpy as np
from scipy import sparse


def _edge_rows(t: np.ndarray, clamped: bool) -> np.ndarray:
    """Constraint rows on (w, w_x, w_y, w_xx, w_xy, w_yy) for an edge with unit tangent t."""
    tx, ty = t
    nx, ny = -ty, tx
    rows = [[1, 0, 0, 0, 0, 0],                               # w
            [0, tx, ty, 0, 0, 0],                             # w_t
            [0, 0, 0, tx * tx, 2 * tx * ty, ty * ty]]         # w_tt
    if clamped:
        rows += [[0, nx, ny, 0, 0, 0],                        # w_n
                 [0, 0, 0, tx * nx, tx * ny + ty * nx, ty * ny]]  # w_nt
    return np.array(rows, float)


def edge_constraint_transform(basis, facets: np.ndarray, clamped: bool = True,
                              tol: float = 1e-10) -> sparse.csr_matrix:
    """Sparse T (n_dofs × n_free) whose range is the exactly constrained Argyris space.

    Parameters
    ----------
    basis
        scikit-fem ``Basis`` with an Argyris element.
    facets
        Indices of the constrained (straight) boundary facets.
    clamped
        True: w = 0 and ∂w/∂n = 0 (clamped plate). False: w = 0 only (membrane).
    """
    mesh = basis.mesh
    nodal = basis.nodal_dofs
    edges = mesh.facets[:, facets]
    tangents = mesh.p[:, edges[1]] - mesh.p[:, edges[0]]
    tangents /= np.linalg.norm(tangents, axis=0)
    rows_at: dict[int, list[np.ndarray]] = {}
    for k in range(edges.shape[1]):
        r = _edge_rows(tangents[:, k], clamped)
        for v in edges[:, k]:
            rows_at.setdefault(int(v), []).append(r)
    fixed = np.zeros(basis.N, bool)
    fixed[nodal[:, list(rows_at)].ravel()] = True
    if clamped:
        fixed[basis.facet_dofs[0, facets]] = True
    free = np.flatnonzero(~fixed)
    rows, cols, vals = [free], [np.arange(len(free))], [np.ones(len(free))]
    ncol = len(free)
    for v, blocks in rows_at.items():
        _, s, vh = np.linalg.svd(np.vstack(blocks))
        s = np.concatenate([s, np.zeros(6 - len(s))])
        for vec in vh[s < tol]:
            nz = np.abs(vec) > 1e-14
            rows.append(nodal[nz, v])
            cols.append(np.full(nz.sum(), ncol))
            vals.append(vec[nz])
            ncol += 1
    return sparse.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                             shape=(basis.N, ncol))


def clamp_transform(basis, clamped_facets: np.ndarray) -> sparse.csr_matrix:
    """T for the clamped plate (see :func:`edge_constraint_transform`)."""
    return edge_constraint_transform(basis, clamped_facets, clamped=True)
