"""Sparse maps from dof vectors to fields at quadrature points.

The nonlinear membrane terms are evaluated pointwise, so the hot loop needs
∂w/∂x, ∂w/∂y and the in-plane strains at every quadrature point as sparse products
(no assembler call per step): ``G @ w`` gives the field at the points, ``G.T @ (dx * f)``
is the weak-form load of a pointwise quantity f.
"""
from __future__ import annotations

import numpy as np
from scipy import sparse


def field_at_points(basis, component) -> sparse.csr_matrix:
    """Matrix (n_elements·n_qp × n_dofs) whose product with a dof vector is ``component``.

    ``component(field)`` picks the quantity from each local basis function's
    ``DiscreteField`` (e.g. ``lambda f: f.grad[0]``), an array (n_elements, n_qp).
    """
    nel, nqp = basis.nelems, basis.X.shape[1]
    rows = np.arange(nel * nqp).reshape(nel, nqp)
    r, c, v = [], [], []
    for i, phi in enumerate(basis.basis):
        vals = np.asarray(component(phi[0]))
        r.append(rows.ravel())
        c.append(np.repeat(basis.element_dofs[i], nqp))
        v.append(vals.ravel())
    return sparse.csr_matrix((np.concatenate(v), (np.concatenate(r), np.concatenate(c))),
                             shape=(nel * nqp, basis.N))


def point_weights(basis) -> np.ndarray:
    """Quadrature weight × |det J| at every point, flattened like :func:`field_at_points`."""
    return np.asarray(basis.dx).ravel()
