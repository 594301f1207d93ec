"""Factorised sparse direct solves behind one small interface.

MKL PARDISO through ``pypardiso`` where it is installed (x86_64; fastest on the
Argyris step matrices), else SuperLU with COLAMD ordering (portable; never the
MMD_AT_PLUS_A ordering, which is ~1000× slower to factor on these matrices).
"""
from __future__ import annotations

import glob
import importlib.util
import os
import sys

import numpy as np
from scipy import sparse
from scipy.sparse.linalg import splu


class FactorizationError(RuntimeError):
    """A matrix that cannot be factorised (non-finite entries, singular, indefinite)."""


def backend_name() -> str:
    """The sparse direct solver in use: ``pardiso`` where pypardiso is installed, else
    ``superlu`` (looked up, not imported: importing it loads MKL)."""
    return "pardiso" if importlib.util.find_spec("pypardiso") is not None else "superlu"


def _import_pypardiso():
    """pypardiso, with MKL named for it first. Without ``PYPARDISO_MKL_RT`` pypardiso
    finds MKL by a recursive glob of the Python prefix on every solver it builds, one of
    them at import (0.7–0.9 s each here, and a plate builds three): MKL is looked for once
    where its wheel puts it (``<prefix>/lib``) and the library found is named in the
    environment, so every later solver, and child processes, load it directly."""
    if "PYPARDISO_MKL_RT" not in os.environ:
        found = sorted(glob.glob(os.path.join(sys.prefix, "lib", "*mkl_rt*")), key=len)
        if found:
            os.environ["PYPARDISO_MKL_RT"] = found[0]
    try:
        import pypardiso
    except OSError:          # the hint did not load: let pypardiso search as it does
        os.environ.pop("PYPARDISO_MKL_RT", None)
        import pypardiso
    return pypardiso


def _pardiso_solver(pypardiso):
    """A new PyPardisoSolver (MKL located by :func:`_import_pypardiso`)."""
    try:
        solver = pypardiso.PyPardisoSolver()
    except OSError:          # the hint did not load: let pypardiso search as it does
        os.environ.pop("PYPARDISO_MKL_RT", None)
        solver = pypardiso.PyPardisoSolver()
    name = getattr(solver.libmkl, "_name", None)
    if name:
        os.environ.setdefault("PYPARDISO_MKL_RT", name)
    return solver


def _set_options(solver, mtype: int, refine: bool, matching: bool = True) -> None:
    """PARDISO's defaults for ``mtype`` (``pardisoinit``); without ``refine`` no iterative
    refinement of a solve (iparm(8) = 0), unless the factorisation perturbed pivots. The
    default, two steps a solve, costs two more back-substitutions and products with the
    matrix: on the paper plate's harmonic-balance preconditioner a solve takes 0.038 s
    without them against 0.273 s with, to 5.9e-13 of the refined solution
    (docs/performance.md, benchmarks/pardiso_settings.py). Without ``matching`` a
    general matrix is factorised without PARDISO's weighted matching (iparm(13) = 0)."""
    import ctypes

    solver.set_matrix_type(mtype)
    init = getattr(solver.libmkl, "pardisoinit", None)
    if (refine and matching) or init is None or not hasattr(solver, "pt"):   # its defaults
        return
    init(solver.pt.ctypes.data_as(ctypes.POINTER(solver._pt_type[0])),
         ctypes.byref(ctypes.c_int32(mtype)),
         solver.iparm.ctypes.data_as(ctypes.POINTER(ctypes.c_int32)))
    if not refine:
        solver.iparm[7] = 0
    if not matching:
        solver.iparm[12] = 0


class Factorized:
    """``solve(b)`` with a matrix factorised once.

    Raises :class:`FactorizationError` for a matrix with non-finite entries or one the
    solver cannot factorise. PARDISO is run as symmetric positive definite (the plate's
    step and in-plane matrices), or with ``symmetric=False`` as a general real matrix
    (LU with pivoting: the harmonic-balance Jacobian, which damping makes unsymmetric).
    With ``refine`` PARDISO refines every solve iteratively (its default, two steps);
    without, only where the factorisation perturbed pivots. SuperLU never refines.
    ``matching`` (general matrices): PARDISO's weighted matching before the ordering, its
    default, which steadies the pivots of hard indefinite matrices; a preconditioner
    whose solves GMRES corrects goes without it (the paper plate's harmonic-balance
    preconditioner factorises in 3.8 s without against 5.4 s with, its factor 2.6 %
    smaller). ``copy=False`` keeps a CSR ``matrix`` itself for the solves (its indices
    sorted in place) instead of a copy: for a caller that drops its own reference (the
    harmonic-balance preconditioner of `fine`, 340 MB).
    """

    def __init__(self, matrix, backend: str = "auto", symmetric: bool = True,
                 refine: bool = False, matching: bool = True, copy: bool = True):
        matrix = sparse.csr_matrix(matrix)
        if not np.all(np.isfinite(matrix.data)):
            raise FactorizationError("the matrix has non-finite entries")
        self.shape = matrix.shape
        self.backend = backend
        if backend in ("auto", "pardiso"):
            try:
                pypardiso = _import_pypardiso()
                self._solver = _pardiso_solver(pypardiso)
                _set_options(self._solver, 2 if symmetric else 11, refine, matching)
                self._matrix = sparse.triu(matrix, format="csr") if symmetric else \
                    (matrix.copy() if copy else matrix)
                self._matrix.sort_indices()
                try:
                    self._solver.factorize(self._matrix)
                except pypardiso.pardiso_wrapper.PyPardisoError as exc:
                    raise FactorizationError(f"PARDISO cannot factorise the matrix ({exc})") \
                        from None
                self.backend = "pardiso"
                self._fast = _FastPardiso.attach(self._solver, self._matrix)
                if self._fast is not None:
                    # pypardiso's copy of the matrix only serves its own solve's check
                    # that the matrix is the factorised one, which the fast solve skips
                    # (the five harmonic blocks of `fine` held 0.5 GB of copies)
                    self._solver.remove_stored_factorization()
                return
            except ImportError:
                if backend == "pardiso":
                    raise
        try:
            self._lu = splu(matrix.tocsc(), permc_spec="COLAMD")
        except RuntimeError as exc:
            raise FactorizationError(f"SuperLU cannot factorise the matrix ({exc})") from None
        self.backend = "superlu"

    def release(self) -> None:
        """Free PARDISO's factorisation now (MKL keeps it outside Python's memory, so
        dropping the object alone would leak it: a harmonic-balance continuation builds a
        3 GB factorisation per point). Called on garbage collection too."""
        solver = getattr(self, "_solver", None)
        if solver is not None:
            try:
                solver.free_memory(everything=True)
            except Exception:  # noqa: BLE001 — at interpreter exit MKL may be gone already
                pass
            self._solver = None

    def __del__(self):
        self.release()

    def solve(self, b: np.ndarray, transposed: bool = False) -> np.ndarray:
        """x with A x = b, or Aᵀ x = b with ``transposed`` (one or several right-hand
        sides)."""
        if self.backend == "pardiso":
            if transposed and self._fast is None:
                raise RuntimeError("a transposed PARDISO solve needs the direct solve phase")
            if self._fast is not None:
                return self._fast.solve(b, transposed)
            return self._solver.solve(self._matrix, np.ascontiguousarray(b))
        return self._lu.solve(b, trans="T" if transposed else "N")


class _FastPardiso:
    """PARDISO's solve phase (33) on a stored factorisation, without pypardiso's per-call
    checks: it compares the whole matrix with the factorised one and re-indexes it on
    every call, which costs about as much as the back-substitution itself."""

    def __init__(self, solver, matrix):
        import ctypes

        self._ct, self._s, self._a = ctypes, solver, matrix
        self._ia = np.ascontiguousarray(matrix.indptr.astype(np.int32) + 1)
        self._ja = np.ascontiguousarray(matrix.indices.astype(np.int32) + 1)

    @classmethod
    def attach(cls, solver, matrix):
        needed = ("_mkl_pardiso", "pt", "_pt_type", "perm", "iparm", "mtype", "msglvl")
        return cls(solver, matrix) if all(hasattr(solver, k) for k in needed) else None

    def solve(self, b, transposed: bool = False):
        ct, s = self._ct, self._s
        saved = int(s.iparm[11])
        # iparm(12) = 2: solve with Aᵀ from the same factorisation (PARDISO reads CSR, so
        # pypardiso's own default sits here too)
        s.iparm[11] = 2 if transposed else saved
        b = np.asfortranarray(b, dtype=float)
        x = np.zeros_like(b)
        err = ct.c_int32(0)
        i32, f64 = ct.POINTER(ct.c_int32), ct.POINTER(ct.c_double)
        s._mkl_pardiso(s.pt.ctypes.data_as(ct.POINTER(s._pt_type[0])), ct.byref(ct.c_int32(1)),
                       ct.byref(ct.c_int32(1)), ct.byref(ct.c_int32(s.mtype)),
                       ct.byref(ct.c_int32(33)), ct.byref(ct.c_int32(self._a.shape[0])),
                       self._a.data.ctypes.data_as(f64), self._ia.ctypes.data_as(i32),
                       self._ja.ctypes.data_as(i32), s.perm.ctypes.data_as(i32),
                       ct.byref(ct.c_int32(1 if b.ndim == 1 else b.shape[1])),
                       s.iparm.ctypes.data_as(i32), ct.byref(ct.c_int32(s.msglvl)),
                       b.ctypes.data_as(f64), x.ctypes.data_as(f64), ct.byref(err))
        s.iparm[11] = saved
        if err.value != 0:
            raise RuntimeError(f"PARDISO solve failed (error {err.value})")
        return np.ascontiguousarray(x)
