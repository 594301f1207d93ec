"""Loads on the plate's regions: uniform pressure of unit resultant over each region.

f_j = ∫_{region j} v dA / A_j in the free coordinates (Tᵀ of the full-dof vector, T the
clamp), so that a pressure p over region j of resultant F = p A_j has the generalised
force F f_j: the ``region`` drive of :meth:`fem.modal.ModalModel.ports` (the default,
``centroid``, is the centroid probe's row: a point force).
"""
from __future__ import annotations

import numpy as np
from skfem import LinearForm

from .operators import region_indicator


@LinearForm
def _weighted_load(v, w):
    """∫ χ v (``w.chi``: a region's indicator)."""
    return w.chi * v


def region_loads(operators) -> np.ndarray:
    """(n_free, N): column j the free-coordinate load of unit total force spread uniformly
    over region j (of a :class:`fem.operators.PlateOperators`)."""
    tm, basis = operators.trimesh, operators.basis
    columns = []
    for j in range(tm.n_regions):
        chi = region_indicator(tm, basis, j)
        load = _weighted_load.assemble(basis, chi=chi)
        area = float(np.sum(basis.dx * chi))
        columns.append(operators.clamp.T @ load / area)
    return np.column_stack(columns)
