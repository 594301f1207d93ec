"""The stretching energy against references that share no code with fem/vonkarman.py or
fem/inplane.py: a closed form (uniform strain, which the clamped in-plane field cannot
relax), and an independent discretisation of the condensed in-plane problem (scikit-fem's
own forms, cubic instead of quadratic elements, plane-stress Lamé constants derived here
from the SI inputs). A wrong membrane modulus, Poisson coupling, shear factor or factor ½
in the strain fails one of them; R* ∝ 1/√α rests on exactly this energy."""
import numpy as np
import pytest

from fem import Material, Prestress, plate_operators
from fem.vonkarman import VonKarmanPlate

PA = 1e-3          # 1 Pa = 1e-3 nN/µm², derived here, not taken from fem.units


def _constants(mat: Material):
    e_h = mat.youngs_modulus_pa * PA * mat.thickness_nm * 1e-3     # Eh, nN/µm
    nu = mat.poisson_ratio
    return e_h / (2 * (1 + nu)), e_h * nu / (1 - nu ** 2)          # μh, λ*h (plane stress)


@pytest.fixture(scope="module")
def plate(coarse_mesh):
    return VonKarmanPlate(plate_operators(coarse_mesh), Material(), Prestress())


def test_uniform_strain_energy_is_the_closed_form(plate, coarse_mesh):
    """Constant membrane strain with u = 0 on every (clamped) edge is already in
    equilibrium: E = e and U = ½ A (2μ e:e + λ* (tr e)²) h."""
    mu, lam = _constants(Material())
    e = (2e-4, -1e-4, 3e-4)               # ε_xx, ε_yy, γ_xy
    n = plate.dx.size
    strain = tuple(np.full(n, c) for c in e)
    cond = plate.condensed_strain(strain)
    assert np.allclose(np.array(cond), np.array(strain), rtol=0, atol=1e-9 * max(e))
    res = plate.membrane_resultants(*cond)
    code = 0.5 * plate.dx @ (res[0] * cond[0] + res[1] * cond[1] + res[2] * cond[2])
    exx, eyy, gxy = e
    density = 2 * mu * (exx ** 2 + eyy ** 2 + 2 * (gxy / 2) ** 2) + lam * (exx + eyy) ** 2
    area = coarse_mesh.geometry.area_um2
    assert code == pytest.approx(0.5 * area * density, rel=1e-10)


def _independent_energy(coarse_mesh, plate, y, element, intorder):
    """U_nl(w) = min_u ½∫ E : hC : E, E = ε(u) + ½∇w⊗∇w, u = 0 on the clamped edges, by
    scikit-fem's own forms on vector Lagrange ``element``."""
    from skfem import Basis, BilinearForm, ElementVector, Functional, LinearForm, condense, solve
    from skfem.helpers import ddot, sym_grad, trace

    from fem.argyris import ElementTriArgyrisLocal

    mu, lam = _constants(Material())
    ib = Basis(coarse_mesh.mesh, ElementVector(element()), intorder=intorder)
    wb = Basis(coarse_mesh.mesh, ElementTriArgyrisLocal(), quadrature=ib.quadrature)
    g = wb.interpolate(plate.T @ y).grad                            # ∇w at ib's points
    e0 = {"exx": 0.5 * g[0] ** 2, "eyy": 0.5 * g[1] ** 2, "exy": 0.5 * g[0] * g[1]}

    def stress(e11, e22, e12):
        tr = e11 + e22
        return 2 * mu * e11 + lam * tr, 2 * mu * e22 + lam * tr, 2 * mu * e12

    @BilinearForm
    def stiffness(u, v, _):
        eu, ev = sym_grad(u), sym_grad(v)
        return 2 * mu * ddot(eu, ev) + lam * trace(eu) * trace(ev)

    @LinearForm
    def load(v, w):
        s11, s22, s12 = stress(w.exx, w.eyy, w.exy)
        ev = sym_grad(v)
        return -(s11 * ev[0, 0] + s22 * ev[1, 1] + 2 * s12 * ev[0, 1])

    fixed = ib.get_dofs(coarse_mesh.clamped_facets).all()
    u = solve(*condense(stiffness.assemble(ib), load.assemble(ib, **e0), D=fixed))
    eu = sym_grad(ib.interpolate(u))

    def density(e11, e22, e12):
        s11, s22, s12 = stress(e11, e22, e12)
        return 0.5 * (s11 * e11 + s22 * e22 + 2 * s12 * e12)
    relaxed = Functional(lambda w: density(eu[0, 0] + w.exx, eu[1, 1] + w.eyy, eu[0, 1] + w.exy))
    unrelaxed = Functional(lambda w: density(w.exx, w.eyy, w.exy))
    return relaxed.assemble(ib, **e0), unrelaxed.assemble(ib, **e0)


@pytest.mark.slow
def test_condensed_stretching_energy_of_a_mode_against_an_independent_solve(plate, coarse_mesh,
                                                                         coarse_modes):
    """Mode 0 at 2.5 nm peak: the code's condensed stretching energy equals an independent
    P2 solve on its quadrature (order 6) to round-off, and converges towards the cubic
    solve from above (coarse: P2 is 1.4 % stiff, `paper` 0.17 %; docs/transient.md)."""
    from skfem import ElementTriP2, ElementTriP3

    from fem.simulation import free_coordinates

    w = coarse_modes.modes[:, 0]
    w = 2.5e-3 * w / np.abs(coarse_modes.vertex_values(w)).max()
    y = free_coordinates(plate.T, w[:, None])[:, 0]
    code = plate.energy(y, 0 * y, 0.0)["stretching"]
    same_space, unrelaxed = _independent_energy(coarse_mesh, plate, y, ElementTriP2, 6)
    assert code == pytest.approx(same_space, rel=1e-9)
    assert unrelaxed > 1.2 * code                     # the in-plane relaxation matters
    cubic, _ = _independent_energy(coarse_mesh, plate, y, ElementTriP3, 12)
    assert cubic < code < 1.02 * cubic
