"""The harmonic balance's preconditioner matrix assembled on a structure built once per
plate (:meth:`fem.harmonic_balance.HarmonicBalance.preconditioner_matrix`).

Every block (i, j) of the preconditioner is Σ_m S_m[i, j] A_m + K_geo(N̄_ij) on one
plate's unknowns: the same sparsity in every block, the operators A_m fixed, and the
geometric stiffness K_geo(a) = ∫ a11 ∂xφ∂xφ + a12 (∂xφ∂yφ + ∂yφ∂xφ) + a22 ∂yφ∂yφ linear in
the weights a at the points. So the blocks' common pattern, each operator's entries on it,
where each element's small geometric matrix goes in it and the order that lays a block
row out are found once; a preconditioner is then sums of entry arrays, one batched
product over the elements a geometric block, and its block rows filled in that order
(docs/performance.md).
"""
from __future__ import annotations

import weakref

import numpy as np
from scipy import sparse

_PATTERNS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def block_pattern(plate, names) -> "BlockPattern":
    """The :class:`BlockPattern` of ``plate`` and the operators ``names``, built on the
    first call and kept while the plate lives (a continuation's every point uses it)."""
    kept = _PATTERNS.setdefault(plate, {})
    if tuple(names) not in kept:
        kept[tuple(names)] = BlockPattern(plate, names)
    return kept[tuple(names)]


class BlockPattern:
    """The common sparsity of the blocks on ``plate`` and where each piece goes in it.

    Parameters
    ----------
    plate
        The :class:`fem.vonkarman.VonKarmanPlate` (its operators and point gradients).
    names
        The operators A_m (attributes of ``plate.operators``) the blocks combine.
    """

    def __init__(self, plate, names):
        ops = plate.operators
        self.n = n = ops.mass.shape[0]
        self.points, cols, self.vx, self.vy = _element_groups(plate.gx, plate.gy)
        r = cols.shape[1]
        e_rows, e_cols = np.repeat(cols, r, axis=1).ravel(), np.tile(cols, (1, r)).ravel()
        keep = (e_rows >= 0) & (e_cols >= 0)
        union = sparse.csr_matrix((np.ones(keep.sum()), (e_rows[keep], e_cols[keep])), (n, n))
        for m in names:
            union = union + abs(getattr(ops, m))
        union = union.tocsr()
        union.sum_duplicates()
        union.sort_indices()
        self.indptr, self.indices, self.nnz = union.indptr, union.indices, union.nnz
        keys = _keys(union)
        # each operator's entries on the pattern (zeros where it has none)
        self.data = {m: np.bincount(_positions(keys, n, a.row, a.col), a.data,
                                    minlength=self.nnz)
                     for m, a in ((m, getattr(ops, m).tocoo()) for m in names)}
        self.element_target = np.full(e_rows.shape, self.nnz, dtype=np.int32)  # pads: dropped
        self.element_target[keep] = _positions(keys, n, e_rows[keep], e_cols[keep])
        self._orders = {}

    def geometric(self, a11, a22, a12) -> np.ndarray:
        """K_geo of the point weights a (with the points' dx in them), on the pattern."""
        pts, vx, vy = self.points, self.vx, self.vy
        w11, w22, w12 = (np.where(pts >= 0, a[pts], 0.0)[:, :, None] for a in (a11, a22, a12))
        k = np.matmul(vx.transpose(0, 2, 1), w11 * vx + w12 * vy) + \
            np.matmul(vy.transpose(0, 2, 1), w12 * vx + w22 * vy)
        return np.bincount(self.element_target, k.ravel(), minlength=self.nnz + 1)[:self.nnz]

    def assemble(self, pairs, k: int, entries) -> sparse.csr_matrix:
        """The k × k block matrix with the blocks ``pairs`` ((i, j), each n × n on the
        pattern) and their entry arrays ``entries`` (in the order of ``pairs``), filled
        block row by block row (each row's entries from its blocks in column order)."""
        n, lengths = self.n, np.diff(self.indptr)
        rows = {}
        for b, (i, j) in enumerate(pairs):
            rows.setdefault(i, []).append((j, b))
        counts = np.zeros(k * n, dtype=np.int64)
        for i, blocks in rows.items():
            counts[i * n:(i + 1) * n] = len(blocks) * lengths
        indptr = np.r_[0, np.cumsum(counts)]
        indices, data = np.empty(indptr[-1], dtype=np.int32), np.empty(indptr[-1])
        for i, blocks in sorted(rows.items()):
            blocks, order = sorted(blocks), self._order(len(blocks))
            at = slice(indptr[i * n], indptr[(i + 1) * n])
            indices[at] = np.concatenate([self.indices + j * n for j, _ in blocks])[order]
            data[at] = np.concatenate([entries[b] for _, b in blocks])[order]
        return sparse.csr_matrix((data, indices, indptr), (k * n, k * n))

    def _order(self, c: int) -> np.ndarray:
        """The order that lays c blocks' entries, laid end to end, out row by row."""
        if c not in self._orders:
            rows = np.repeat(np.arange(self.n), np.diff(self.indptr))
            self._orders[c] = np.argsort(np.tile(rows, c), kind="stable").astype(np.int32)
        return self._orders[c]


def _keys(a) -> np.ndarray:
    """row·n + column of every stored entry of the CSR ``a`` (sorted indices): ascending."""
    rows = np.repeat(np.arange(a.shape[0], dtype=np.int64), np.diff(a.indptr))
    return rows * a.shape[1] + a.indices


def _positions(keys: np.ndarray, n: int, r: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Where each (r, c) sits among the entries whose :func:`_keys` are ``keys`` (n
    columns; every pair is among them)."""
    return np.searchsorted(keys, r.astype(np.int64) * n + c)


def _element_groups(gx, gy):
    """The points in runs that touch the same unknowns (an element's), as arrays padded
    to the longest run and the most unknowns: (points, unknowns, ∂xφ, ∂yφ) with −1 for
    padding (its ∂φ zero)."""
    u = (abs(gx) + abs(gy)).tocsr()
    u.sort_indices()
    n_pts, n = u.shape
    row_len = np.diff(u.indptr)
    r = int(row_len.max())
    rows = np.repeat(np.arange(n_pts), row_len)
    slot = np.arange(u.nnz) - u.indptr[rows]
    cols = np.full((n_pts, r), -1)
    cols[rows, slot] = u.indices
    keys = _keys(u)
    padded = []
    for g in (gx.tocoo(), gy.tocoo()):
        v = np.zeros((n_pts, r))
        v[g.row, slot[_positions(keys, n, g.row, g.col)]] = g.data
        padded.append(v)
    new = np.r_[True, np.any(cols[1:] != cols[:-1], axis=1)]
    group = np.cumsum(new) - 1
    start = np.flatnonzero(new)
    at = np.arange(n_pts) - start[group]
    q = int(at.max()) + 1
    points = np.full((len(start), q), -1)
    points[group, at] = np.arange(n_pts)
    vx, vy = (np.zeros((len(start), q, r)) for _ in range(2))
    vx[group, at], vy[group, at] = padded
    return points, cols[start], vx, vy
