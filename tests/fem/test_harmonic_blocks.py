"""The preconditioner assembled on the plate's block pattern (fem/harmonic_blocks.py) is
the matrix that scipy's sparse products and ``bmat`` make of the same blocks."""
import numpy as np
import pytest
from scipy import sparse

from fem.harmonic_balance import HarmonicBalance
from fem.harmonic_blocks import _element_groups, block_pattern
from fem.modal import modal_model
from fem.steady import lifted_start
from reduction.starts import apriori_chiral_orbit


def _reference(hb, x, reach):
    """Block (i, j) = Σ_m S_m[i, j] A_m + gᵀ [[a11, a12], [a12, a22]] g by sparse products."""
    p, e, k = hb.plate, hb._e, hb.basis.size
    h = np.repeat(hb.basis.harmonics, 2)
    d = hb.delta_prime
    weights = {"mass": 1.0, "damping": 1.0, "k0": 1.0, "k_cos": d, "k_sin": d}
    _, _, _, (n11, n22, n12) = p.stretching(hb.at_samples(x))
    g = sparse.vstack([p.gx, p.gy]).tocsr()
    w = (2.0 / hb.basis.samples) * p.dx
    blocks = [[None] * k for _ in range(k)]
    for i in range(k):
        for j in range(k):
            if reach is not None and abs(h[i] - h[j]) > reach:
                continue
            a11, a22, a12 = ((n @ (e[:, i] * e[:, j])) * w for n in (n11, n22, n12))
            geo = g.T @ sparse.bmat([[sparse.diags(a11), sparse.diags(a12)],
                                     [sparse.diags(a12), sparse.diags(a22)]]) @ g
            blocks[i][j] = geo + sum(wt * hb._s[m][i, j] * getattr(p.operators, m)
                                     for m, wt in weights.items())
    return sparse.bmat(blocks, format="csr")


@pytest.fixture(scope="module")
def balance():
    model = modal_model("coarse", 0.1)
    hb = HarmonicBalance.of_modal(model, (1, 3), delta_prime=0.1)
    return hb, lifted_start(hb, apriori_chiral_orbit(model))


@pytest.mark.parametrize("reach", [0, 2])
def test_the_assembled_preconditioner_is_the_sparse_products_one(balance, reach):
    hb, x = balance
    ref, got = _reference(hb, x, reach), hb.preconditioner_matrix(x, reach)
    assert abs(ref - got).max() <= 1e-14 * abs(ref).max()
    again = hb.at(0.13).preconditioner_matrix(x, reach)       # the pattern kept, δ′ moved
    assert abs(_reference(hb.at(0.13), x, reach) - again).max() <= 1e-14 * abs(ref).max()


def test_the_element_groups_hold_the_point_gradients(balance):
    p = balance[0].plate
    points, cols, vx, vy = _element_groups(p.gx, p.gy)
    assert points.shape[0] == p.ops.trimesh.mesh.t.shape[1]       # one run an element
    for dense, v in ((p.gx, vx), (p.gy, vy)):
        r = np.broadcast_to(points[:, :, None], v.shape)
        c = np.broadcast_to(cols[:, None, :], v.shape)
        ok = (r >= 0) & (c >= 0)
        rebuilt = sparse.csr_matrix((v[ok], (r[ok], c[ok])), dense.shape)
        assert abs(rebuilt - dense).max() == 0
    assert block_pattern(p, ("mass",)) is block_pattern(p, ("mass",))
