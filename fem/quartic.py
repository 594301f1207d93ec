"""The exact stretching energy of the von Kármán plate on a modal basis: a quartic form in
the modal coordinates, built once from one in-plane solve per mode pair."""
from __future__ import annotations

import functools

import numpy as np
from scipy.linalg.blas import dsymv


class StretchingQuartic:
    """U_nl(q) = ½ Σ q_l q_m q_n q_p A[(l,m),(n,p)] on the basis ``phi`` (columns, free coords).

    ``matrix`` may be given (a cached A for the same basis) instead of being built.
    """

    def __init__(self, p, phi, matrix: np.ndarray | None = None):
        n = phi.shape[1]
        self.pairs = self.mode_pairs(n)
        self.matrix = self.build(p, phi) if matrix is None else np.asarray(matrix)
        # q_l q_m summed over ordered pairs: off-diagonal pairs count twice
        self.index = np.zeros((n, n), int)
        for i, (l, m) in enumerate(self.pairs):
            self.index[l, m] = self.index[m, l] = i
        self.weight = np.array([1.0 if l == m else 2.0 for l, m in self.pairs])
        self._left, self._right = np.array(self.pairs, dtype=np.int64).reshape(-1, 2).T
        # A is symmetric, so its C-ordered array read as Fortran (the transpose, no copy)
        # is A for BLAS: dsymv on it beats the packed dspmv 1.5× on one BLAS thread (48
        # against 69 µs a force on `coarse`'s 34 modes), 2× on two
        # (benchmarks/modal_force.py)
        self.matrix = np.ascontiguousarray(self.matrix)
        self._blas = self.matrix.T
        self.n = n

    @staticmethod
    def mode_pairs(n: int) -> list[tuple[int, int]]:
        """(l, m) with l ≤ m: the index of the packed quartic."""
        return [(l, m) for l in range(n) for m in range(l, n)]

    @classmethod
    def build(cls, p, phi, block: int = 64, chunk_floats: int = 2 ** 22) -> np.ndarray:
        """A = ∫ E_lm · hC · E_np dx from one in-plane solve per mode pair.

        With E = e + ε(u), u the in-plane field that equilibrates e (K u = r = −L e, L e
        the load of hC : e), equilibrium ∫ ε(v) · hC E = 0 for every in-plane v turns the
        form into A_ij = ∫ e_i · hC e_j dx − u_iᵀ r_j: the pairs' in-plane fields are held
        (free dofs × pairs), not their strains at the points (3 × points × pairs, ten
        times more on `paper`: 4.6 GB for the 61 modes of the ring of five). Solves take
        ``block`` pairs at once; e is recomputed from the mode gradients over blocks of
        points of ``chunk_floats`` values.
        """
        pairs = np.array(cls.mode_pairs(phi.shape[1]))
        n_pairs = len(pairs)
        gx, gy = p.gx @ phi, p.gy @ phi                      # (points, n)

        def strains(rows, l, m):
            """e_lm = ½∇w_l ⊗ ∇w_m (sym.) at the points ``rows``: three (points, pairs)."""
            ax, ay, bx, by = gx[rows][:, l], gy[rows][:, l], gx[rows][:, m], gy[rows][:, m]
            return 0.5 * ax * bx, 0.5 * ay * by, 0.5 * (ax * by + ay * bx)

        def inplane_load(a):
            """r = −L e for the pairs a … a + block (free dofs, pairs)."""
            l, m = pairs[a:a + block].T
            return -p.inplane.load(p.dx[:, None], *p.membrane_resultants(*strains(slice(None), l, m)))

        u = np.empty((len(p.inplane.free), n_pairs))
        for a in range(0, n_pairs, block):
            u[:, a:a + block] = p.solve_inplane(inplane_load(a))
        out = np.empty((n_pairs, n_pairs))
        for a in range(0, n_pairs, block):       # − u_iᵀ r_j, r recomputed (sparse products)
            out[:, a:a + block] = -(u.T @ inplane_load(a))
        del u
        step = max(1, chunk_floats // (3 * n_pairs))
        l, m = pairs.T
        for start in range(0, len(p.dx), step):  # + ∫ e_i · hC e_j dx
            rows = slice(start, start + step)
            e = strains(rows, l, m)
            ne = p.membrane_resultants(*e)
            w = p.dx[rows][:, None]
            out += sum(x.T @ (w * y) for x, y in zip(e, ne))
        return 0.5 * (out + out.T)

    def restricted(self, modes) -> "StretchingQuartic":
        """The same quartic on the sub-basis ``modes`` (increasing column indices): the
        exact energy of motions that leave every other mode at rest."""
        modes = [int(i) for i in modes]
        if sorted(set(modes)) != modes or not (0 <= modes[0] and modes[-1] < self.n):
            raise ValueError(f"modes must be increasing indices below {self.n}, not {modes}")
        old = {pair: i for i, pair in enumerate(self.pairs)}
        keep = [old[(modes[a], modes[b])] for a, b in self.mode_pairs(len(modes))]
        return StretchingQuartic(None, np.empty((0, len(modes))),
                                 self.matrix[np.ix_(keep, keep)])

    def packed_arrays(self):
        """(left, right, weight, A for BLAS): the pairs p = (left[p], right[p]), their
        weights and the quartic as ``dsymv`` reads it, for a compiled force
        (fem/modal_rhs.py)."""
        return self._left, self._right, self.weight, self._blas

    def pair_products(self, q):
        """w_p q_l q_m over the packed pairs p = (l, m) (off-diagonal pairs count twice)."""
        return q[self._left] * q[self._right] * self.weight

    def energy(self, q) -> float:
        """U_nl(q) (fJ)."""
        pp = self.pair_products(q)
        return 0.5 * pp @ self.matrix @ pp

    def force(self, q) -> np.ndarray:
        """∂U_nl/∂q = 2 Σ A[(k,m),(n,p)] q_m q_n q_p (q of shape (n,) or (n, runs))."""
        if np.ndim(q) == 2:
            s = self.matrix @ (q[self._left] * q[self._right] * self.weight[:, None])
            return 2 * np.einsum("kmr,mr->kr", s[self.index], q)
        s = dsymv(1.0, self._blas, self.pair_products(q))
        return 2 * (s[self.index] @ q)

    def jacobian(self, q) -> np.ndarray:
        """∂f_nl/∂q = T pp unpacked, one ``dsymv`` as in the force (:attr:`tangent_matrix`)."""
        return dsymv(1.0, self.tangent_matrix.T, self.pair_products(q))[self.index]

    @functools.cached_property
    def tangent_matrix(self) -> np.ndarray:
        """T (P × P, symmetric): the tangent packed over the pairs is T pp.

        With a[k,m,j,p] = A[(k,m),(j,p)], f_k = 2 Σ a[k,m,n,p] q_m q_n q_p gives
        ∂f_k/∂q_j = 2 Σ a[k,j,n,p] q_n q_p + 4 Σ a[k,m,j,p] q_m q_p: both quadratic forms in
        q, so T = 2A + 4B with B[(k,j),(m,p)] = ½(a[k,m,j,p] + a[k,p,j,m]) (symmetric in
        k ↔ j, m ↔ p and (k,j) ↔ (m,p) by A's symmetries). One product costs P², as the
        force does, where Dᵀ A D (D = ∂pp/∂q) cost 2P² in a sparse kernel: 0.5 ms against
        ~30 µs a tangent on `paper`'s 34 modes (benchmarks/modal_force.py). Built on first
        use, in row blocks (a second P × P array).
        """
        a, idx = self.matrix, self.index
        k, j = self._left, self._right
        out = np.empty_like(a)
        step = max(1, 2 ** 22 // len(k))
        for r in range(0, len(k), step):
            kr, jr = k[r:r + step, None], j[r:r + step, None]
            out[r:r + step] = 2 * a[r:r + step] + 2 * (a[idx[kr, k], idx[jr, j]]
                                                       + a[idx[kr, j], idx[jr, k]])
        return out
