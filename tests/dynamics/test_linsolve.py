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


def test_pardiso_backend_matches_dense_and_pypardiso_s_own_solve():
    pypardiso = pytest.importorskip("pypardiso")   # optional, x86_64 only; SuperLU above
    a, b = _spd()
    f = Factorized(a, backend="pardiso")
    assert f.backend == "pardiso"
    exact = np.linalg.solve(a.toarray(), b)
    for rhs, ref in ((b[:, 0], exact[:, 0]), (b, exact)):
        fast = f.solve(rhs)
        assert fast.shape == ref.shape
        assert np.allclose(fast, ref, rtol=1e-10, atol=1e-12)
        assert np.allclose(fast, pypardiso.spsolve(a, rhs), rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("backend", ["superlu", "pardiso"])
def test_unsymmetric_systems_are_solved_as_general_matrices(backend):
    if backend == "pardiso":
        pytest.importorskip("pypardiso")
    a, b = _spd()
    skew = sparse.random(a.shape[0], a.shape[0], density=0.01, random_state=3)
    a = (a + 5 * (skew - skew.T)).tocsr()          # damping makes the HB Jacobian like this
    exact = np.linalg.solve(a.toarray(), b)
    x = Factorized(a, backend=backend, symmetric=False).solve(b)
    assert np.allclose(x, exact, rtol=1e-9, atol=1e-11)


@pytest.mark.parametrize("symmetric, matching", [(True, True), (False, True), (False, False)])
def test_unrefined_pardiso_solves_are_the_refined_ones_on_a_badly_scaled_system(symmetric,
                                                                                 matching):
    """Without iterative refinement (the default), and for a general matrix without the
    weighted matching (the harmonic-balance preconditioner's), a solve of a system with
    condition number ~1e10 stays within 1e-8 of the refined one and of a dense solve."""
    pytest.importorskip("pypardiso")
    a, b = _spd()
    s = sparse.diags(np.logspace(0, 5, a.shape[0]))
    a = (s @ a @ s).tocsr()
    if not symmetric:
        skew = sparse.random(a.shape[0], a.shape[0], density=0.01, random_state=3)
        a = (a + s @ (skew - skew.T) @ s).tocsr()
    assert np.linalg.cond(a.toarray()) > 1e9
    exact = np.linalg.solve(a.toarray(), b)
    plain = Factorized(a, backend="pardiso", symmetric=symmetric, matching=matching).solve(b)
    refined = Factorized(a, backend="pardiso", symmetric=symmetric, refine=True).solve(b)
    scale = np.abs(exact).max()
    assert np.abs(plain - exact).max() < 1e-8 * scale
    assert np.abs(plain - refined).max() < 1e-8 * scale
