"""Hill's system of a large sparse model over a band of drive frequencies, by projection.

Hill's matrix (:mod:`dynamics.hill`) is quadratic in the drive frequency ω:

    A(ω) = P0 + ω P1 + ω² P2,   P2 = −I⊗M,   P1 = −2 N Ω ⊗ M + i I⊗C,
    P0 = [K_{n−m}] − N²Ω² ⊗ M + i N Ω ⊗ C      (N = diag of the sideband orders n).

A plate has ~10⁴ free coordinates, so a factorisation per frequency (~1 min on `paper`)
is out. Instead A is factorised at a few anchor frequencies ω_a, and the exact solutions
there and their first derivatives in ω (moments: X⁽ᵏ⁾ = −A_a⁻¹ (A′ X⁽ᵏ⁻¹⁾ + ½A″ X⁽ᵏ⁻²⁾)),
for the loads and, for the noise, for the adjoint read-outs (Aᴴ Y = Rᴴ), span a basis V.
On it the band is a small dense problem, V^H A(ω) V z = V^H b, solved at every ω (a
two-sided rational Krylov projection). Every answer carries its true residual
|A(ω) V z − b|/|b|, computed with the sparse operators: where the worst exceeds the
tolerance an anchor is added there, so the accuracy is measured, not assumed.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse

from .bounds import NotConverged
from .hill import LinearResponse, in_sideband_zero
from .linsolve import Factorized

MAX_ANCHORS = 8
"""Anchors (factorisations) one band may take; past them it stops
(:class:`dynamics.bounds.NotConverged`) rather than answer above its tolerance."""


def _real_form(a: sparse.spmatrix) -> sparse.csr_matrix:
    """[[Re, −Im], [Im, Re]]: the complex system as a real one (PARDISO is real here)."""
    re, im = a.real.tocsr(), a.imag.tocsr()
    return sparse.bmat([[re, -im], [im, re]], format="csr")


class _ComplexSolver:
    """A factorised complex sparse matrix: solves with it and with its adjoint."""

    def __init__(self, a):
        self.n = a.shape[0]
        self._f = Factorized(_real_form(a), symmetric=False)

    def solve(self, b: np.ndarray, adjoint: bool = False) -> np.ndarray:
        # the real form of Aᴴ is the transpose of A's
        x = self._f.solve(np.concatenate([b.real, b.imag]), transposed=adjoint)
        return x[: self.n] + 1j * x[self.n:]

    def release(self):
        self._f.release()


@dataclass(frozen=True)
class BandHill:
    """Hill's system of a sparse model (module docstring).

    Attributes
    ----------
    mass, damping
        M and C (sparse, n × n).
    coefficients
        {k: K_k}: the nonzero Fourier coefficients of K(t) = Σ_k K_k e^{ikΩt}.
    omega
        Ω (rad per time unit).
    harmonics
        The sideband orders kept.
    tolerance
        The largest relative residual accepted at any frequency.
    """

    mass: sparse.spmatrix
    damping: sparse.spmatrix
    coefficients: dict
    omega: float
    harmonics: tuple
    tolerance: float = 1e-9

    @property
    def n(self) -> int:
        """Number of positions."""
        return self.mass.shape[0]

    def operators(self):
        """(P0, P1, P2), sparse complex."""
        hs, eye = np.array(self.harmonics, float), sparse.identity(len(self.harmonics))
        big_n = sparse.diags(hs * self.omega)
        m, c = sparse.csr_matrix(self.mass), sparse.csr_matrix(self.damping)
        blocks = [[self.coefficients.get(hn - hm) for hm in self.harmonics]
                  for hn in self.harmonics]
        coupling = sparse.bmat(blocks, format="csr", dtype=complex)
        p0 = coupling - sparse.kron(big_n @ big_n, m) + 1j * sparse.kron(big_n, c)
        p1 = -2 * sparse.kron(big_n, m) + 1j * sparse.kron(eye, c)
        p2 = -sparse.kron(eye, m)
        return p0.tocsr(), p1.tocsr(), p2.tocsr()

    def band(self, omegas, loads, readout, thermal_energy: float = 0.0, moments: int = 3,
             progress=None):
        """(:class:`LinearResponse`, PSD (P, n_out) or None, record) over ``omegas``.

        ``loads`` (n, n_in), ``readout`` (n_out, n) as in
        :meth:`dynamics.hill.HillSystem.response`; the PSD as in
        :meth:`~dynamics.hill.HillSystem.noise_psd` where ``thermal_energy`` > 0. The
        record: anchors, basis size, worst residuals. ``progress(text)`` after each anchor.
        """
        omegas = np.atleast_1d(np.asarray(omegas, float))
        loads = np.asarray(loads.toarray() if sparse.issparse(loads) else loads)
        readout = np.asarray(readout.toarray() if sparse.issparse(readout) else readout)
        b = in_sideband_zero(loads, self.harmonics)
        e = in_sideband_zero(readout.conj().T, self.harmonics)
        p = self.operators()
        noise = thermal_energy > 0
        basis = np.zeros((b.shape[0], 0), dtype=complex)
        anchors, worst = [], None
        while True:
            a = 0.5 * (omegas[0] + omegas[-1]) if not anchors else omegas[worst]
            anchors.append(float(a))
            basis = _extend(basis, self._moments(p, a, b, e if noise else None, moments))
            x, y, res_x, res_y = self._project(p, basis, omegas, b, e if noise else None)
            res = np.maximum(res_x, res_y)
            worst = int(np.argmax(res))
            if progress:
                progress(f"anchor {len(anchors)} at {a:.6g}: basis {basis.shape[1]}, worst "
                         f"residual {res[worst]:.1e}")
            if res[worst] <= self.tolerance:
                break
            if len(anchors) >= MAX_ANCHORS:
                raise NotConverged(f"the band's projection did not converge: worst residual "
                                   f"{res[worst]:.1e} at {omegas[worst]:.6g} after "
                                   f"{MAX_ANCHORS} anchors (tolerance {self.tolerance:.0e})")
        s, n = len(self.harmonics), self.n
        xs = x.reshape(len(omegas), s, n, -1)
        transfer = np.einsum("on,psnk->psok", readout, xs)
        psd = None
        if noise:
            ys = y.reshape(len(omegas), s, n, -1)
            c = sparse.csr_matrix(self.damping)
            psd = np.stack([np.einsum("snj,snj->j", ys[q].conj(),
                                      np.stack([c @ ys[q, k] for k in range(s)])).real
                            for q in range(len(omegas))]) * 2 * thermal_energy / np.pi
        record = {"anchors": anchors, "basis": int(basis.shape[1]),
                  "max_residual": float(res.max()), "tolerance": self.tolerance}
        return LinearResponse(omegas, self.harmonics, transfer), psd, record

    def _moments(self, p, a: float, b, e, moments: int) -> np.ndarray:
        """Exact solutions at ``a`` and their ω-derivatives (and the adjoint's)."""
        p0, p1, p2 = p
        solver = _ComplexSolver(p0 + a * p1 + a * a * p2)
        d1, d2 = p1 + 2 * a * p2, p2
        out = []
        try:
            for rhs, adjoint in ((b, False), (e, True)) if e is not None else ((b, False),):
                op1, op2 = (d1.conj().T, d2.conj().T) if adjoint else (d1, d2)
                prev, cur = None, solver.solve(rhs, adjoint)
                out.append(cur)
                for _ in range(moments):
                    nxt = op1 @ cur + (op2 @ prev if prev is not None else 0)
                    prev, cur = cur, -solver.solve(nxt, adjoint)
                    out.append(cur)
        finally:
            solver.release()
        return np.hstack(out)

    def _project(self, p, basis, omegas, b, e):
        """Projected solutions and their true relative residuals at every ω."""
        pv = [op @ basis for op in p]
        small = [basis.conj().T @ q for q in pv]
        rb = basis.conj().T @ b
        x, res_x = [], []
        y, res_y = [], []
        re = basis.conj().T @ e if e is not None else None
        ph = [op.conj().T @ basis for op in p] if e is not None else None
        for w in omegas:
            a_r = small[0] + w * small[1] + w * w * small[2]
            z = np.linalg.solve(a_r, rb)
            av = pv[0] + w * pv[1] + w * w * pv[2]
            x.append(basis @ z)
            res_x.append(np.linalg.norm(av @ z - b) / np.linalg.norm(b))
            if e is not None:
                zy = np.linalg.solve(a_r.conj().T, re)
                ahv = ph[0] + w * ph[1] + w * w * ph[2]
                y.append(basis @ zy)
                res_y.append(np.linalg.norm(ahv @ zy - e) / np.linalg.norm(e))
        zero = np.zeros(len(omegas))
        return (np.stack(x), np.stack(y) if y else None, np.array(res_x),
                np.array(res_y) if res_y else zero)


def _extend(basis: np.ndarray, new: np.ndarray) -> np.ndarray:
    """``basis`` with the orthonormalised part of ``new`` not in its span (twice
    Gram–Schmidt; columns whose remainder is below 1e-10 of their norm dropped)."""
    out = basis
    for col in new.T:
        v = col.copy()
        norm0 = np.linalg.norm(v)
        for _ in range(2):
            if out.shape[1]:
                v -= out @ (out.conj().T @ v)
        nv = np.linalg.norm(v)
        if norm0 > 0 and nv > 1e-10 * norm0:
            out = np.column_stack([out, v / nv])
    return out
