"""The harmonic balance's preconditioner (:meth:`fem.harmonic_balance.HarmonicBalance.preconditioner`):
each harmonic's block factorised, the blocks between neighbouring harmonics applied in
one forward block Gauss–Seidel sweep.

Block (i, j) of the matrix it splits (i, j over the basis functions, the cosine and sine
of each kept harmonic) is Σ_m S_m[i, j] A_m + K_geo(N̄_ij): J_lin's block and the geometric
stiffness of the sampled stretching resultants N̄_ij = (2/T)∫φ_iφ_j N dt. It leaves out
the condensed material part of the stretching tangent, which the Krylov solver makes up
for. The blocks between harmonics are the pump's (harmonics 2 apart) and the geometric
stiffness's (the even harmonics of N). Leaving them all out, each harmonic's block alone,
took 38 Jacobian products to a relative 1e-6 at a `paper` point of the 1:3 loop; the
block-tridiagonal matrix (harmonics 2 apart) factorised whole took 18 for a factor 4.6×
larger; its lower triangle applied by the sweep, each harmonic's block factorised as
before, takes 19 (docs/performance.md).
"""
from __future__ import annotations

import numpy as np
from scipy import sparse

from dynamics.linsolve import Factorized

from .harmonic_blocks import block_pattern


class BlockPieces:
    """The blocks of the preconditioner matrix of ``balance`` (a
    :class:`fem.harmonic_balance.HarmonicBalance`) at the unknowns ``x``: their entries
    on the plate's block pattern, or the point weights of their geometric stiffness."""

    def __init__(self, balance, x: np.ndarray):
        p = self.plate = balance.plate
        d = balance.delta_prime
        self.scales = {"mass": 1.0, "damping": 1.0, "k0": 1.0, "k_cos": d, "k_sin": d}
        self.s, self.e = balance._s, balance._e
        self.pattern = block_pattern(p, tuple(self.scales))
        self.stretched = bool(p.nonlinear and np.any(x))
        if self.stretched:
            self.resultants = p.stretching(balance.at_samples(x))[3]
            self.w = (2.0 / balance.basis.samples) * p.dx
        self._geo = {}                      # the symmetric geometric blocks, once

    def point_weights(self, i: int, j: int):
        """(a11, a22, a12): N̄_ij at the points, times their dx."""
        e = self.e[:, i] * self.e[:, j]
        return tuple((n @ e) * self.w for n in self.resultants)

    def entries(self, i: int, j: int):
        """Block (i, j) on the pattern: an entry array, or the scalar 0 where it is empty."""
        pat = self.pattern
        blk = sum(wt * self.s[m][i, j] * pat.data[m] for m, wt in self.scales.items()
                  if self.s[m][i, j] != 0.0)
        if self.stretched:
            key = (min(i, j), max(i, j))
            if key not in self._geo:
                self._geo[key] = pat.geometric(*self.point_weights(i, j))
            blk = blk + self._geo[key]
        return blk

    def matrix(self, blocks, k: int) -> sparse.csr_matrix:
        """The k × k block matrix of ``blocks`` ((row, column, (i, j)): block (i, j) placed
        at (row, column)), the empty ones left out except on the diagonal."""
        pairs, entries = [], []
        for r, c, (i, j) in blocks:
            blk = self.entries(i, j)
            if not np.isscalar(blk) or r == c:  # a matrix in every block row and column
                pairs.append((r, c))
                entries.append(np.broadcast_to(blk, (self.pattern.nnz,)))
        return self.pattern.assemble(pairs, k, entries)


def preconditioner_matrix(balance, x: np.ndarray, reach: int | None = 0) -> sparse.csr_matrix:
    """The blocks between harmonics at most ``reach`` apart (None: all), assembled."""
    k, h = balance.basis.size, np.repeat(balance.basis.harmonics, 2)
    return BlockPieces(balance, x).matrix(
        [(i, j, (i, j)) for i in range(k) for j in range(k)
         if reach is None or abs(h[i] - h[j]) <= reach], k)


class BlockGaussSeidel:
    """One forward block Gauss–Seidel sweep over the harmonics, lowest first: harmonic a
    solves its own factorised block with the couplings to the harmonics below it (at
    most ``reach`` apart) applied to their solutions, without assembling those.

    Parameters
    ----------
    balance, x
        The harmonic balance and the unknowns the preconditioner is built at.
    reach
        The harmonics apart whose blocks the sweep applies (2: the neighbours).
    """

    def __init__(self, balance, x: np.ndarray, reach: int = 2):
        pieces = BlockPieces(balance, x)
        harmonics = balance.basis.harmonics
        self.n, self.k, p = balance.n, balance.basis.size, pieces.plate
        self._solves = [Factorized(pieces.matrix([(r, c, (2 * a + r, 2 * a + c))
                                                  for r in range(2) for c in range(2)], 2),
                                   symmetric=False, matching=False, copy=False).solve
                        for a in range(len(harmonics))]
        self._gx, self._gy, self._gxT, self._gyT = p.gx, p.gy, p.gxT, p.gyT
        self._ops = p.operators
        self._below = [[(b, self._coupling(pieces, a, b)) for b in range(a)
                        if abs(harmonics[a] - harmonics[b]) <= reach]
                       for a in range(len(harmonics))]

    @staticmethod
    def _coupling(pieces, a: int, b: int):
        """Block row a, column b: each operator's 2 × 2 weights, and the geometric
        stiffness's point weights (3, 2, 2, points) or None."""
        rows, cols = slice(2 * a, 2 * a + 2), slice(2 * b, 2 * b + 2)
        linear = [(m, wt * pieces.s[m][rows, cols]) for m, wt in pieces.scales.items()
                  if wt != 0.0 and np.any(pieces.s[m][rows, cols])]
        geo = None
        if pieces.stretched:
            w = [[pieces.point_weights(2 * a + r, 2 * b + c) for c in range(2)] for r in range(2)]
            geo = np.array([[[w[r][c][q] for c in range(2)] for r in range(2)]
                            for q in range(3)])      # [a11, a22, a12][row][column]: (3, 2, 2, points)
        return linear, geo

    def _apply(self, coupling, y: np.ndarray) -> np.ndarray:
        """A coupling block times y (n, 2): Σ_m A_m y Sᵀ plus gᵀ [[a11, a12], [a12, a22]] g y."""
        linear, geo = coupling
        out = sum((getattr(self._ops, m) @ y) @ s.T for m, s in linear) if linear else 0.0
        if geo is not None:
            a11, a22, a12 = geo
            vx, vy = self._gx @ y, self._gy @ y
            fx = np.column_stack([sum(a11[r, c] * vx[:, c] + a12[r, c] * vy[:, c] for c in range(2))
                                  for r in range(2)])
            fy = np.column_stack([sum(a12[r, c] * vx[:, c] + a22[r, c] * vy[:, c] for c in range(2))
                                  for r in range(2)])
            out = out + self._gxT @ fx + self._gyT @ fy
        return out

    def solve(self, r: np.ndarray) -> np.ndarray:
        """y with (D + L) y = r: D each harmonic's block, L the couplings to those below."""
        rc = np.asarray(r).reshape(self.n, self.k, order="F")
        y = np.empty_like(rc)
        for a, solve in enumerate(self._solves):
            rhs = rc[:, 2 * a:2 * a + 2]
            for b, coupling in self._below[a]:
                rhs = rhs - self._apply(coupling, y[:, 2 * b:2 * b + 2])
            y[:, 2 * a:2 * a + 2] = solve(rhs.ravel(order="F")).reshape(self.n, 2, order="F")
        return y.ravel(order="F")
