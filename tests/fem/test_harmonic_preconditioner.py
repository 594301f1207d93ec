"""The harmonic balance's block Gauss–Seidel preconditioner (fem/harmonic_preconditioner.py)
solves with the lower block triangle of the assembled matrix whose blocks between
harmonics two apart it applies without assembling them."""
import numpy as np
import pytest
from scipy import sparse

from fem.harmonic_balance import HarmonicBalance
from fem.harmonic_preconditioner import BlockGaussSeidel
from fem.modal import modal_model
from fem.steady import lifted_start
from reduction.starts import apriori_chiral_orbit


@pytest.fixture(scope="module")
def balance():
    model = modal_model("coarse", 0.1)
    hb = HarmonicBalance.of_modal(model, (1, 3, 5), delta_prime=0.15)
    return hb, lifted_start(hb, apriori_chiral_orbit(model))


def _lower_triangle(hb, x, reach):
    """The blocks of the assembled matrix in a harmonic's row and a harmonic at or below."""
    a = hb.preconditioner_matrix(x, reach).tocoo()
    harmonic = lambda i: (i // hb.n) // 2  # noqa: E731 — unknowns column by column
    keep = harmonic(a.row) >= harmonic(a.col)
    return sparse.csr_matrix((a.data[keep], (a.row[keep], a.col[keep])), a.shape)


@pytest.mark.parametrize("scale", [0.0, 1.0, 3.0])
def test_the_sweep_solves_with_the_lower_block_triangle(balance, scale):
    """At rest (the pump's couplings only) and at the chiral start and three times it
    (the geometric stiffness's too): (D + L) y = r to the LU's round-off, and the sweep
    differs from each harmonic's block alone (the couplings are applied)."""
    hb, x = balance
    x = scale * x
    r = np.random.default_rng(1).standard_normal(hb.size)
    y = BlockGaussSeidel(hb, x).solve(r)
    lower = _lower_triangle(hb, x, 2)
    assert np.linalg.norm(lower @ y - r) < 1e-9 * np.linalg.norm(r)
    alone = BlockGaussSeidel(hb, x, reach=0).solve(r)
    assert np.linalg.norm(hb.preconditioner_matrix(x) @ alone - r) < 1e-9 * np.linalg.norm(r)
    assert np.linalg.norm(alone - y) > 1e-3 * np.linalg.norm(y)


def test_the_sweep_reaches_every_harmonic_below_when_asked(balance):
    """With a reach over the whole basis the sweep solves with the whole lower triangle."""
    hb, x = balance
    r = np.random.default_rng(2).standard_normal(hb.size)
    y = BlockGaussSeidel(hb, x, reach=4).solve(r)
    lower = _lower_triangle(hb, x, None)
    assert np.linalg.norm(lower @ y - r) < 1e-9 * np.linalg.norm(r)
