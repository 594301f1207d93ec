"""The factorised direct solves: every backend against a dense solve of the same SPD system."""
import numpy as np
import pytest
from scipy import sparse

from dynamics.linsolve import Factorized


def _spd(n=300, seed=0):
    rng = np.random.default_rng(seed)
    a = sparse.random(n, n, density=0.02, random_state=seed)
    return (a @ a.T + sparse.identity(n) * n).tocsr(), rng.standard_normal((n, 3))


def test_superlu_backend_solves_spd_systems():
    a, b = _spd()
    f = Factorized(a, backend="superlu")
    assert f.backend == "superlu"
    exact = np.linalg.solve(a.toarray(), b)
    assert np.allclose(f.solve(b[:, 0]), exact[:, 0], rtol=1e-10, atol=1e-12)
    assert np.allclose(f.solve(b), exact, rtol=1e-10, atol=1e-12)


def test_pardiso_fast_solve_matches_the_public_path():
    pytest.importorskip("pypardiso")   # optional, x86_64 only; SuperLU is tested above
    a, b = _spd()
    f = Factorized(a, backend="pardiso")
    assert f.backend == "pardiso" and f._fast is not None
    exact = np.linalg.solve(a.toarray(), b)
    for rhs, ref in ((b[:, 0], exact[:, 0]), (b, exact)):
        fast = f.solve(rhs)
        assert fast.shape == ref.shape
        assert np.allclose(fast, ref, rtol=1e-10, atol=1e-12)
        assert np.allclose(fast, f._solver.solve(f._matrix, np.ascontiguousarray(rhs)),
                           rtol=1e-12, atol=1e-14)
