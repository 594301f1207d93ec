"""Factorised sparse direct solves behind one small interface.

MKL PARDISO through ``pypardiso`` where it is installed (x86_64; fastest on the
Argyris step matrices), else SuperLU with COLAMD ordering (portable; never the
MMD_AT_PLUS_A ordering, which is ~1000× slower to factor on these matrices).
"""
from __future__ import annotations

import numpy as np
from scipy import sparse
from scipy.sparse.linalg import splu


class Factorized:
    """``solve(b)`` with a matrix factorised once."""

    def __init__(self, matrix, backend: str = "auto"):
        matrix = sparse.csr_matrix(matrix)
        self.shape = matrix.shape
        self.backend = backend
        if backend in ("auto", "pardiso"):
            try:
                import pypardiso

                self._solver = pypardiso.PyPardisoSolver()
                self._solver.set_matrix_type(2)   # real symmetric positive definite
                self._matrix = sparse.triu(matrix, format="csr")
                self._solver.factorize(self._matrix)
                self.backend = "pardiso"
                return
            except ImportError:
                if backend == "pardiso":
                    raise
        self._lu = splu(matrix.tocsc(), permc_spec="COLAMD")
        self.backend = "superlu"

    def solve(self, b: np.ndarray) -> np.ndarray:
        if self.backend == "pardiso":
            return self._solver.solve(self._matrix, np.ascontiguousarray(b))
        return self._lu.solve(b)
