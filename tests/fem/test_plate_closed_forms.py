"""The Argyris plate against closed forms and an independent P2 membrane solve."""
import numpy as np
import pytest
from scipy.sparse.linalg import eigsh
from skfem import Basis, BilinearForm, ElementTriP2, FacetBasis, Functional, MeshTri
from skfem.helpers import dot, grad

from fem import Material, Prestress, boundary_layer_width_um, forms, plate_operators
from fem.argyris import ElementTriArgyrisLocal
from fem.clamp import edge_constraint_transform
from fem.convergence import observed_order
from fem.eigen import lowest_modes
from meshes import load_mesh

CLAMPED_SQUARE = 35.985  # ω a² √(ρh/D), fundamental of the clamped square plate


def _square_omegas(refine, clamped, n=2):
    m = MeshTri.init_sqsymmetric().refined(refine)
    b = Basis(m, ElementTriArgyrisLocal(), intorder=10)
    mass = forms.mass.assemble(b)
    if clamped:   # D = 1, ν = 0.3, ρh = 1, no tension
        k = forms.bending_stiffness_matrix(forms.hessian_product.assemble(b),
                                           forms.laplacian_product.assemble(b), 1.0, 0.3)
    else:         # membrane: N0 = 1, D = 0, w = 0 on the edges only
        chi = np.ones((m.t.shape[1], b.X.shape[1]))
        k = forms.geometric_stiffness.assemble(b, chi=chi)
    t = edge_constraint_transform(b, m.boundary_facets(), clamped=clamped)
    lam, _ = lowest_modes(k, mass, t, n)
    return np.sqrt(lam)


def test_clamped_square_plate_fundamental_and_order():
    w = np.array([_square_omegas(r, clamped=True)[0] for r in (1, 2, 3)])
    assert abs(w[-1] - CLAMPED_SQUARE) / CLAMPED_SQUARE < 2e-5
    # errors fall fast: the clamped 90° corners cap the order of the quintic element
    assert observed_order(*w, 2.0) > 3.0
    assert np.all(np.diff(w) < 0) or abs(w[-1] - w[-2]) < 1e-4  # monotone from above


def test_square_membrane_matches_closed_form_with_high_order():
    exact = np.pi * np.sqrt([2.0, 5.0])  # modes (1,1) and (1,2)/(2,1)
    errs = []
    for r in (1, 2):
        w = _square_omegas(r, clamped=False)
        errs.append(abs(w[0] - exact[0]) / exact[0])
    assert abs(w[1] - exact[1]) / exact[1] < 1e-9
    assert errs[-1] < 1e-10
    # quintic elements, smooth solution: eigenvalue error ~ h^10
    assert np.log2(errs[0] / errs[1]) > 8


@pytest.fixture(scope="module")
def paper_ops():
    return plate_operators(load_mesh("paper"))


@pytest.fixture(scope="module")
def p2_membrane():
    """Independent membrane solve: P2 Lagrange, w = 0 on the edges, paper mesh refined once."""
    mat, ps = Material(), Prestress()
    m = load_mesh("paper").mesh.refined(1)
    b = Basis(m, ElementTriP2())
    k = BilinearForm(lambda u, v, w: dot(grad(u), grad(v))).assemble(b) * ps.base_tension(mat)
    mm = BilinearForm(lambda u, v, w: u * v).assemble(b) * mat.areal_density
    free = b.complement_dofs(b.get_dofs().all())
    lam, vec = eigsh(k[free][:, free], k=4, M=mm[free][:, free], sigma=0)
    order = np.argsort(lam)
    x = np.zeros((b.N, 4))
    x[free] = vec[:, order]
    return b, mm, np.sqrt(lam[order]), x


@pytest.mark.slow
def test_tension_only_limit_agrees_with_p2_membrane(paper_ops, p2_membrane):
    mat, ps = Material(), Prestress()
    tm = paper_ops.trimesh
    t = edge_constraint_transform(paper_ops.basis, tm.clamped_facets, clamped=False)
    lam, _ = lowest_modes(paper_ops.tension_matrix(mat, ps), paper_ops.mass_matrix(mat), t, 4)
    w_argyris = np.sqrt(lam)
    _, _, w_p2, _ = p2_membrane
    assert np.allclose(w_argyris[[0, 1, 3]], w_p2[[0, 1, 3]], rtol=1e-4)


@pytest.mark.slow
def test_clamped_plate_shift_matches_boundary_layer_estimate(paper_ops, p2_membrane):
    """Clamping a tense plate shrinks the membrane by ℓ = √(D/N0) along the edges:
    λ ≈ λ_m + (N0/ρh) ℓ ∮ (∂φ/∂n)² ds / ∫ φ² (Hadamard), to O(ℓ²)."""
    mat, ps = Material(), Prestress()
    lam, _ = lowest_modes(paper_ops.stiffness_matrix(mat, ps), paper_ops.mass_matrix(mat),
                          paper_ops.clamp, 4)
    w_plate = np.sqrt(lam)
    b, mm, w_m, x = p2_membrane
    fb = FacetBasis(b.mesh, ElementTriP2())
    n0, ell = ps.base_tension(mat), boundary_layer_width_um()
    flux = Functional(lambda w: dot(grad(w.phi), w.n) ** 2)
    for i in (0, 1, 3):
        dn2 = flux.assemble(fb, phi=fb.interpolate(x[:, i]))
        estimate = np.sqrt(w_m[i] ** 2 + n0 * ell * dn2 / (x[:, i] @ mm @ x[:, i]))
        shift = w_plate[i] - w_m[i]
        assert shift > 0
        assert abs(w_plate[i] - estimate) < 0.1 * shift
