"""The von Kármán plate with in-plane inertia kept: the reference for the quasi-static choice.

State x = (y, u): flexural free coordinates and in-plane P2 dofs, mass
blockdiag(ρh M_w, ρh M_u). In-plane waves are ~300× faster than the flexural modes,
so at flexural time steps ωΔt ≫ 1 for them: generalized-α (ρ∞ < 1) damps those
modes, and the in-plane field follows its quasi-static equilibrium. The test
``test_inplane_inertia_agrees_with_quasi_static`` compares the two on a short run;
:class:`fem.vonkarman.VonKarmanPlate` (quasi-static, one in-plane solve per force
evaluation, no stiff modes) is what the transient uses.
"""
from __future__ import annotations

import numpy as np
from scipy import sparse

from .vonkarman import VonKarmanPlate


class VonKarmanPlateInPlaneInertia:
    """M ẍ + C ẋ + f(x, t) = 0 with x = (y, u); same physics as ``plate`` otherwise."""

    def __init__(self, plate: VonKarmanPlate):
        from skfem import Basis, ElementTriP2, ElementVector, BilinearForm

        self.plate = p = plate
        tm = p.ops.trimesh
        from .vonkarman import NONLINEAR_ORDER
        basis = Basis(tm.mesh, ElementVector(ElementTriP2()), intorder=max(NONLINEAR_ORDER, 4))
        m_u = BilinearForm(lambda u, v, w: u[0] * v[0] + u[1] * v[1]).assemble(basis)
        free = p.inplane.free
        m_u = p.material.areal_density * m_u[free][:, free]
        self.nw = p.mass.shape[0]
        self.mass = sparse.block_diag([p.mass, m_u]).tocsr()
        self.damping = sparse.block_diag([p.damping, sparse.csr_matrix(m_u.shape)]).tocsr()
        self.mass_damping, self.inertia_correction = None, None
        self.norm_weights = self.mass.diagonal()
        self.kuu = p.inplane.stiffness(p.dx, p.c_mod, p.nu)
        # the prestress acts on w exactly (assembled G_j), its in-plane load pointwise
        T = p.T
        self.g_regions = [(n0 * (T.T @ p.ops.matrices[f"geometric_{j}"] @ T)).tocsr()
                          for j, n0 in enumerate(p.n0_regions)]
        self.region = np.repeat(tm.region, p.dx.size // tm.n_triangles)

    def split(self, x):
        """(y, u) of a state."""
        return x[: self.nw], x[self.nw:]

    def force(self, x: np.ndarray, t: float) -> np.ndarray:
        """Flexural and in-plane internal forces."""
        p = self.plate
        y, u = self.split(x)
        factors = p.modulation.factors(t)
        wx, wy = p.gx @ y, p.gy @ y
        enl = (0.5 * wx * wx, 0.5 * wy * wy, wx * wy) if p.nonlinear else (0 * wx,) * 3
        eu = p.inplane.strains(u)
        ne = p.membrane_resultants(*(eu[i] + enl[i] for i in range(3)))
        dx = p.dx
        fw = p.bending @ y + sum(f * (g @ y) for f, g in zip(factors, self.g_regions))
        fw = fw + p.gxT @ (dx * (ne[0] * wx + ne[2] * wy)) + p.gyT @ (dx * (ne[2] * wx + ne[1] * wy))
        n0 = p.s * (p.n0_regions * factors)[self.region]
        fu = p.inplane.load(dx, ne[0] + n0, ne[1] + n0, ne[2])
        return np.concatenate([fw, fu])

    def tangent(self, x, t):
        """Block diagonal: K_lin(t) and K_uu (the coupling left to Newton)."""
        return sparse.block_diag([self.plate.linear_stiffness(t), self.kuu]).tocsr()

    def initial_inplane(self, y, t: float = 0.0) -> np.ndarray:
        """The quasi-static u for y at t (a consistent start)."""
        p = self.plate
        wx, wy = p.gx @ y, p.gy @ y
        enl = (0.5 * wx * wx, 0.5 * wy * wy, wx * wy)
        n0 = p.s * (p.n0_regions * p.modulation.factors(t))[self.region]
        nl = p.membrane_resultants(*enl)
        return p.solve_inplane(-p.inplane.load(p.dx, nl[0] + n0, nl[1] + n0, nl[2]))
