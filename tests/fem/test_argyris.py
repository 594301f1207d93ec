"""The local-basis Argyris element and the exact clamp."""
import numpy as np
from skfem import Basis, ElementTriArgyris, FacetBasis, MeshTri

from fem.argyris import ElementTriArgyrisLocal
from fem.clamp import edge_constraint_transform
from fem.operators import argyris_basis


def test_local_basis_equals_scikit_fem_on_a_well_conditioned_mesh():
    m = MeshTri.init_sqsymmetric().refined(1)
    ours = Basis(m, ElementTriArgyrisLocal(), intorder=6)
    ref = Basis(m, ElementTriArgyris(), intorder=6)
    for a, b in zip(ours.basis, ref.basis):
        assert np.allclose(np.asarray(a[0]), np.asarray(b[0]), atol=1e-9)
        assert np.allclose(a[0].grad, b[0].grad, atol=1e-8)
        assert np.allclose(a[0].hess, b[0].hess, atol=1e-6)


def _gradient_jump(element_type, mesh):
    """Largest jump of ∇w across interior facets for a random dof vector, relative."""
    interior = np.setdiff1d(np.arange(mesh.facets.shape[1]), mesh.boundary_facets())
    sides = [FacetBasis(mesh, element_type(), facets=interior, side=s, intorder=4) for s in (0, 1)]
    x = np.random.default_rng(0).standard_normal(sides[0].N)
    g0, g1 = (np.asarray(b.interpolate(x).grad) for b in sides)
    return np.abs(g0 - g1).max() / np.abs(g0).max()


def test_tiny_far_elements_stay_c1():
    # elements of size ~1e-3 at distance ~2: the global Vandermonde loses most digits
    m = MeshTri.init_sqsymmetric().refined(1).scaled(2e-3).translated((2.0, 1.0))
    ours = _gradient_jump(ElementTriArgyrisLocal, m)
    assert ours < 1e-9
    # The stock element is the negative control: it must lose C¹ here, and how it loses it
    # depends on round-off (library versions, BLAS): a large jump, or a Vandermonde that
    # is singular to working precision so that its inverse is refused outright.
    try:
        stock = _gradient_jump(ElementTriArgyris, m)
    except np.linalg.LinAlgError:
        return
    assert stock > 1e3 * ours


def test_clamp_is_exact_along_edges(coarse_mesh):
    basis = argyris_basis(coarse_mesh, intorder=6)
    facets = coarse_mesh.clamped_facets
    t = edge_constraint_transform(basis, facets)
    x = t @ np.random.default_rng(1).standard_normal(t.shape[1])
    fb = FacetBasis(coarse_mesh.mesh, basis.elem, facets=facets, intorder=8)
    w = fb.interpolate(x)
    dwdn = np.einsum("i...,i...->...", w.grad, fb.normals)
    interior = basis.interpolate(x)
    scale = np.abs(np.asarray(interior)).max()
    assert np.abs(np.asarray(w)).max() < 1e-10 * scale
    assert np.abs(dwdn).max() < 1e-9 * np.abs(interior.grad).max()


def test_clamp_keeps_exactly_the_normal_curvature_and_fixes_six_corners(coarse_mesh):
    basis = argyris_basis(coarse_mesh, intorder=2)
    facets = coarse_mesh.clamped_facets
    t = edge_constraint_transform(basis, facets)
    verts = np.unique(coarse_mesh.mesh.facets[:, facets])
    n_fixed_nodal = 6 * len(verts)
    n_fixed = n_fixed_nodal + len(facets)  # plus every edge's normal-derivative dof
    # one free w_nn per straight-edge vertex, none at the 6 corners
    assert t.shape[1] == basis.N - n_fixed + (len(verts) - 6)
    # the kept coordinate is w_nn: Hessian ∝ n⊗n, so the tangential curvature is zero
    x = t @ np.random.default_rng(2).standard_normal(t.shape[1])
    fb = FacetBasis(coarse_mesh.mesh, basis.elem, facets=facets, intorder=8)
    h = fb.interpolate(x).hess
    n = fb.normals
    tang = np.array([-n[1], n[0]])
    wtt = np.einsum("i...,ij...,j...->...", tang, h, tang)
    wnn = np.einsum("i...,ij...,j...->...", n, h, n)
    assert np.abs(wtt).max() < 1e-8 * np.abs(wnn).max()
    assert np.abs(wnn).max() > 0
