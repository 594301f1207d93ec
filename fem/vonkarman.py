"""The von Kármán plate with a modulated, per-region in-plane prestress.

Out-of-plane w: clamped Argyris (C¹). In-plane u: P2, u = 0 on the clamped edges,
condensed by quasi-static equilibrium. Membrane strain e = sym∇u + ½∇w⊗∇w,
resultant N = N0(x, t) I + h C : e (plane stress), bending D[(1−ν)∇∇w:∇∇δw + νΔwΔδw].

Prestress models (``prestress_model``):

* ``equilibrated`` (the reference software's initial stress): N0 enters the in-plane
  balance too, ∫ N : ∇δu = 0, so the jumps of the piecewise N0 across the cuts are
  partly redistributed by u;
* ``prescribed``: N0 acts on w only (∫ (hC:e) : ∇δu = 0), the idealised model.

Because u is linear in its loads, u = u_N0(t) + u_w(w) and the force splits exactly into

* a linear, time-dependent part K_lin(t) w = [K_b + Σ_j N0_j(t) (G_j + s G̃_j)] w, where
  G_j = ∫_j ∇w·∇δw and G̃_j is the geometric stiffness of the in-plane stress that unit
  prestress in region j leaves behind (s = 1 equilibrated, 0 prescribed); assembled once;
* the stretching force of U_nl(w) = min_u ∫ ½ (e(u) + ½∇w⊗∇w)·hC·(…), evaluated at
  the points of a cheaper quadrature (``nonlinear_order``) as sparse products.

Energy: ½ vᵀMv + ½ wᵀK_lin(t) w + U_nl(w) (up to a w-independent function of t),
conserved when N0 is constant and there is no damping.

Everything runs on the free (clamped) coordinates y, w = T y.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy import sparse

from .inplane import inplane_operators
from dynamics.condensed import CondensedTangent
from dynamics.linsolve import Factorized
from dynamics.ring import pump_phases
from .damping import RayleighDamping
from .parametric import ParametricOperators
from .material import Material, Prestress
from .operators import PlateOperators, pointwise_gradients


@dataclass(frozen=True)
class Modulation:
    """N0_j(t) = hσ0 [1 + δ′ cos(Γ t + φ + 2πj/N)] (eq:stressmod), Γ in rad/µs.

    The offset φ (0 unless a run continues another) keeps the pump phase continuous
    when a continuation pumps at a different Γ.
    """

    delta_prime: float = 0.0
    gamma_rad_per_us: float = 0.0
    phase_rad: float = 0.0
    n_regions: int = 3

    def phase(self, t: float) -> float:
        """The pump phase Γt + φ of region 0 (rad)."""
        return self.gamma_rad_per_us * t + self.phase_rad

    @property
    def region_phases(self) -> np.ndarray:
        """2πj/N: the phase offset of region j (:func:`dynamics.ring.pump_phases`)."""
        return pump_phases(self.n_regions)

    def factors(self, t: float) -> np.ndarray:
        """1 + δ′ cos(Γt + φ + 2πj/N) for each region j."""
        return 1 + self.delta_prime * np.cos(self.phase(t) + self.region_phases)


NONLINEAR_ORDER = 6


def plate_description(mesh_key: str, material: Material, prestress: Prestress,
                      prestress_model: str, damping: RayleighDamping,
                      nonlinear_order: int = NONLINEAR_ORDER) -> dict:
    """The whole physical description of a plate (JSON-ready): what
    :class:`fem.parametric.ParametricOperators` were built from and its caches are keyed by."""
    return {"mesh": mesh_key, "material": material.to_dict(), "prestress": prestress.to_dict(),
            "prestress_model": prestress_model, "damping": dataclasses.asdict(damping),
            "nonlinear_order": nonlinear_order}


class VonKarmanPlate:
    """M ÿ + C ẏ + f(y, t) = 0 for the clamped von Kármán trimer plate.

    Parameters
    ----------
    operators
        Cached plate operators of the mesh (Argyris, unit coefficients).
    material, prestress
        Plate material and base prestress σ0 (uniform).
    modulation
        The travelling-wave modulation of the prestress.
    damping
        :class:`fem.damping.RayleighDamping`: C = α_dM M + β_dK K_lin(0).
    prestress_model
        ``equilibrated`` or ``prescribed``.
    nonlinear
        False drops the membrane stretching (the linear prestressed plate).
    nonlinear_order
        Quadrature order of the stretching terms.
    """

    def __init__(self, operators: PlateOperators, material: Material = Material(),
                 prestress: Prestress = Prestress(), modulation: Modulation = Modulation(),
                 damping: RayleighDamping = RayleighDamping(),
                 prestress_model: str = "equilibrated", nonlinear: bool = True,
                 nonlinear_order: int = NONLINEAR_ORDER):
        if prestress_model not in ("equilibrated", "prescribed"):
            raise ValueError(f"prestress model must be equilibrated or prescribed, not '{prestress_model}'")
        self.ops, self.material, self.prestress = operators, material, prestress
        self.modulation = modulation
        self.prestress_model, self.nonlinear = prestress_model, nonlinear
        self.s = 1.0 if prestress_model == "equilibrated" else 0.0
        self.n_regions = operators.trimesh.n_regions
        if modulation.n_regions != self.n_regions:
            raise ValueError(f"the modulation has {modulation.n_regions} regions, the mesh "
                             f"{self.n_regions}")
        self.T = T = operators.clamp
        reduce = lambda m: (T.T @ m @ T).tocsr()  # noqa: E731
        self.n0 = prestress.base_tension(material)           # hσ0, nN/µm
        # hσ0 f_j: region j's static tension (the prestress's region factors f_j, 1 if none)
        self.n0_regions = prestress.resultants(material, self.n_regions)
        self.c_mod, self.nu = material.membrane_stiffness, material.poisson_ratio
        self.mass = reduce(operators.mass_matrix(material))
        self.norm_weights = self.mass.diagonal()      # the integrators' Newton norm
        self.inertia_correction = None
        self.bending = reduce(operators.bending_matrix(material))
        self.delta_k = self._region_stiffness()
        self.k_lin0 = (self.bending + sum(self.delta_k)).tocsr()
        # the eigen-study stiffness (uniform σ0): identical to k_lin0 up to quadrature
        self.k_static = reduce(operators.stiffness_matrix(material, prestress))
        # Σ_j δ′cos(Γt + 2πj/N) ΔK_j = δ′ [cos Γt · K_c − sin Γt · K_s]: two matrices, not N
        ph = modulation.region_phases
        self.k_cos = sum(np.cos(ph[j]) * self.delta_k[j] for j in range(self.n_regions)).tocsr()
        self.k_sin = sum(np.sin(ph[j]) * self.delta_k[j] for j in range(self.n_regions)).tocsr()
        self._stretching_operators(nonlinear_order)
        self.damping = damping.matrix(self.mass, self.k_lin0).tocsr()
        self.mass_damping = damping.mass_proportional
        self.probe = (operators.centroid_probe @ T).tocsr()
        self.operators = ParametricOperators(
            plate_description(operators.trimesh.key, material, prestress, prestress_model,
                              damping, nonlinear_order),
            self.mass, self.damping, damping, self.k_lin0, self.k_cos, self.k_sin,
            tuple(self.delta_k), T, self.probe)

    def _region_stiffness(self) -> list:
        """N0 (G_j + s G̃_j) per region: the stiffness of unit prestress factor in region j,
        with the in-plane stress it leaves behind (equilibrated), on the exact quadrature."""
        from .operators import INTORDER
        tm, T = self.ops.trimesh, self.T
        ip10, dx10 = inplane_operators(tm.mesh, tm.clamped_facets, INTORDER)
        solve10 = Factorized(ip10.stiffness(dx10, self.c_mod, self.nu)).solve
        reg10 = self.ops.arrays["point_region"]
        gx10 = self.ops.matrices["grad_x"] @ T
        gy10 = self.ops.matrices["grad_y"] @ T
        self.u_region, out = [], []
        for j in range(self.n_regions):
            chi = (reg10 == j).astype(float)
            u = solve10(-ip10.load(dx10, chi, chi, np.zeros_like(chi)))
            self.u_region.append(u)
            n11, n22, n12 = chi.copy(), chi.copy(), np.zeros_like(chi)
            if self.s:
                r = self.membrane_resultants(*ip10.strains(u))
                n11, n22, n12 = n11 + r[0], n22 + r[1], n12 + r[2]
            g = (gx10.T @ sparse.diags(dx10 * n11) @ gx10 + gy10.T @ sparse.diags(dx10 * n22) @ gy10
                 + gx10.T @ sparse.diags(dx10 * n12) @ gy10 + gy10.T @ sparse.diags(dx10 * n12) @ gx10)
            out.append((self.n0_regions[j] * g).tocsr())
        self._ip10, self._dx10, self._reg10 = ip10, dx10, reg10
        return out

    def _stretching_operators(self, order: int) -> None:
        """∇w and in-plane strain maps on the cheaper quadrature of the stretching terms."""
        tm, T = self.ops.trimesh, self.T
        pw = pointwise_gradients(tm, order)
        self.gx, self.gy = (pw["grad_x"] @ T).tocsr(), (pw["grad_y"] @ T).tocsr()
        self.gxT, self.gyT = self.gx.T.tocsr(), self.gy.T.tocsr()
        self.dx = pw["point_dx"]
        self.inplane, dx_u = inplane_operators(tm.mesh, tm.clamped_facets, order)
        if not np.allclose(dx_u, self.dx):
            raise RuntimeError("in-plane and flexural quadratures differ")
        self.solve_inplane = Factorized(self.inplane.stiffness(self.dx, self.c_mod, self.nu)).solve

    def membrane_resultants(self, exx, eyy, gxy):
        """hC : e (plane stress) at the points for strains ε_xx, ε_yy, γ_xy (nN/µm)."""
        c, nu = self.c_mod, self.nu
        return c * (exx + nu * eyy), c * (eyy + nu * exx), c * 0.5 * (1 - nu) * gxy

    # --- linear, modulated part ---------------------------------------------
    def linear_force(self, y: np.ndarray, t: float) -> np.ndarray:
        """K_lin(t) y: bending, prestress and its modulation."""
        m = self.modulation
        f = self.k_lin0 @ y
        if m.delta_prime:
            g = m.phase(t)
            f = f + m.delta_prime * (np.cos(g) * (self.k_cos @ y) - np.sin(g) * (self.k_sin @ y))
        return f

    def linear_stiffness(self, t: float) -> sparse.csr_matrix:
        """K_lin(t) = K_b + Σ_j N0_j(t) (G_j + s G̃_j)."""
        c = self.modulation.factors(t) - 1.0
        return (self.k_lin0 + sum(c[j] * self.delta_k[j] for j in range(self.n_regions))).tocsr()

    # --- stretching --------------------------------------------------------------
    def _weights(self, a: np.ndarray) -> np.ndarray:
        """The point weights shaped to multiply ``a`` (one column per state where batched)."""
        return self.dx if a.ndim == 1 else self.dx[:, None]

    def condensed_strain(self, enl):
        """E = e + ε(u(e)): a membrane strain field ``enl`` (ε_xx, ε_yy, γ_xy at the points)
        plus the strain of the in-plane displacement that equilibrates it (one solve).
        Arrays of shape (points, k) are k fields at once (one solve with k right-hand sides)."""
        dx = self._weights(enl[0])
        u = self.solve_inplane(-self.inplane.load(dx, *self.membrane_resultants(*enl)))
        eu = self.inplane.strains(u)
        return tuple(eu[i] + enl[i] for i in range(3))

    def stretching(self, y: np.ndarray):
        """(∇w, stretching strains E, resultants hC:E) at the points, u_w condensed;
        ``y`` one state, or states as the columns of an (n, k) array."""
        wx, wy = self.gx @ y, self.gy @ y
        e = self.condensed_strain((0.5 * wx * wx, 0.5 * wy * wy, wx * wy))
        return wx, wy, e, self.membrane_resultants(*e)

    def _gradient_force(self, wx, wy, n11, n22, n12) -> np.ndarray:
        """∫ N ∇w · ∇δy for resultants N and slopes ∇w at the points."""
        dx = self._weights(wx)
        return self.gxT @ (dx * (n11 * wx + n12 * wy)) + self.gyT @ (dx * (n12 * wx + n22 * wy))

    def stretching_force(self, y: np.ndarray) -> np.ndarray:
        """∂U_nl/∂y: the force of the condensed membrane stretching (one state, or the
        columns of an (n, k) array)."""
        wx, wy, _, n = self.stretching(y)
        return self._gradient_force(wx, wy, *n)

    def stretching_derivative(self, y: np.ndarray, v: np.ndarray, state=None) -> np.ndarray:
        """The exact condensed tangent of the stretching applied to v: d f_nl(y)[v].

        N(y) ∇v (geometric part) plus dN ∇w, where dN = hC:dE is the resultant of the
        strain change ∇w⊙∇v with its in-plane equilibrium (one in-plane solve per column);
        the same operator as ``tangent(exact=True)`` without forming the condensed matrix.
        ``y`` and ``v`` one state each, or (n, k) arrays of matching columns; ``state`` is
        ``stretching(y)`` where the caller has it already (many v about one y).
        """
        wx, wy, _, (n11, n22, n12) = self.stretching(y) if state is None else state
        vx, vy = self.gx @ v, self.gy @ v
        de = self.condensed_strain((wx * vx, wy * vy, wx * vy + wy * vx))
        d11, d22, d12 = self.membrane_resultants(*de)
        # N ∇v + dN ∇w summed at the points first: one product with each of ∂x, ∂y back
        dx = self._weights(wx)
        return (self.gxT @ (dx * (n11 * vx + n12 * vy + d11 * wx + d12 * wy))
                + self.gyT @ (dx * (n12 * vx + n22 * vy + d12 * wx + d22 * wy)))

    def projected_stretching_tangents(self, y: np.ndarray, phi: np.ndarray) -> np.ndarray:
        """Φᵀ d f_nl(y_k) Φ for each column y_k of ``y``, (k, m, m): the exact condensed
        stretching tangent on the span of ``phi`` without applying it to Φ.

        Geometric part ∫ N ∇φ_i·∇φ_j; material part ∫ e_i : hC E_j with e_j = ∇w⊙∇φ_j and
        E_j its condensed strain, which (the condensation being hC-orthogonal) is
        ∫ e_i : hC e_j − L_iᵀ K_uu⁻¹ L_j, L_j the in-plane load of hC e_j: one in-plane
        solve of m right-hand sides a state, and no products back onto the mesh.
        """
        vx, vy = self.gx @ phi, self.gy @ phi
        wx, wy, _, (n11, n22, n12) = self.stretching(y)
        w, zero = self.dx, np.zeros(len(self.dx))
        out = []
        for k in range(y.shape[1]):
            a, b = wx[:, k], wy[:, k]
            # e_j = e¹ ∂xφ_j + e² ∂yφ_j with e¹ = (a, 0, b), e² = (0, b, a): the geometric
            # and the direct material part are one 2×2 weight Q a point on (∂xφ, ∂yφ), and
            # the resultants hC e_j are s¹ ∂xφ_j + s² ∂yφ_j (all weighted by the points' dx)
            s1 = [w * r for r in self.membrane_resultants(a, zero, b)]
            s2 = [w * r for r in self.membrane_resultants(zero, b, a)]
            q11 = w * n11[:, k] + a * s1[0] + b * s1[2]
            q12 = w * n12[:, k] + a * s2[0] + b * s2[2]
            q22 = w * n22[:, k] + b * s2[1] + a * s2[2]
            gram = vx.T @ (q11[:, None] * vx + q12[:, None] * vy) + \
                vy.T @ (q12[:, None] * vx + q22[:, None] * vy)
            load = self.inplane.load(1.0, *(p[:, None] * vx + q[:, None] * vy
                                            for p, q in zip(s1, s2)))
            out.append(gram - load.T @ self.solve_inplane(load))
        return np.array(out)

    # --- the problem interface ------------------------------------------------
    def force(self, y: np.ndarray, t: float) -> np.ndarray:
        """Internal force f(y, t) = ∂U/∂y."""
        f = self.linear_force(y, t)
        return f + self.stretching_force(y) if self.nonlinear else f

    def tangent(self, y: np.ndarray, t: float, exact: bool = False):
        """K_lin(t) plus the geometric stiffness of the current stretching resultants.

        The material part of the stretching tangent is left out by default: beside the
        step's mass term it only slows Newton slightly at the plate's amplitudes. With
        ``exact`` the whole condensed tangent is returned, as a
        :class:`dynamics.condensed.CondensedTangent`: K_ww = K_lin + G + B_wᵀ hC B_w,
        K_wu = B_wᵀ hC B_u, K_uu the in-plane stiffness, with B_w = ∂(½∇w⊗∇w)/∂y and
        B_u the in-plane strain maps; large amplitudes need it.
        """
        k = self.linear_stiffness(t)
        if not (self.nonlinear and np.any(y)):
            return k
        wx, wy, _, (n11, n22, n12) = self.stretching(y)
        d = lambda a: sparse.diags(self.dx * a)  # noqa: E731
        geo = (self.gxT @ d(n11) @ self.gx + self.gyT @ d(n22) @ self.gy
               + self.gxT @ d(n12) @ self.gy + self.gyT @ d(n12) @ self.gx)
        if not exact:
            return (k + geo).tocsr()
        diag = sparse.diags
        bw = (diag(wx) @ self.gx, diag(wy) @ self.gy, diag(wy) @ self.gx + diag(wx) @ self.gy)
        bu = (self.inplane.exx, self.inplane.eyy, self.inplane.gxy)

        def hc(b):      # hC b in Voigt form (ε_xx, ε_yy, γ_xy), weighted by the points
            w, nu = diag(self.dx * self.c_mod), self.nu
            return (w @ (b[0] + nu * b[1]), w @ (nu * b[0] + b[1]), 0.5 * (1 - nu) * w @ b[2])
        pair = lambda a, b: sum(a[i].T @ b[i] for i in range(3))  # noqa: E731
        return CondensedTangent((k + geo + pair(bw, hc(bw))).tocsr(), pair(bw, hc(bu)).tocsr(),
                                self.inplane.stiffness(self.dx, self.c_mod, self.nu).tocsr())

    def energy(self, y: np.ndarray, v: np.ndarray, t: float) -> dict:
        """Kinetic, linear (bending + prestress) and stretching energy (fJ)."""
        kinetic = 0.5 * v @ (self.mass @ v)
        linear = 0.5 * y @ self.linear_force(y, t)
        stretch = 0.0
        if self.nonlinear:
            _, _, e, ne = self.stretching(y)
            stretch = 0.5 * float(self.dx @ (ne[0] * e[0] + ne[1] * e[1] + ne[2] * e[2]))
        return {"kinetic": kinetic, "linear": linear, "stretching": stretch,
                "total": kinetic + linear + stretch}

    def effective_modulation(self, weight: np.ndarray | None = None) -> np.ndarray:
        """M[i, j]: mean isotropic tension in region i per unit prestress change in region j.

        ``weight`` (at the mass-quadrature points, e.g. |∇φ|² of a mode) weights the
        mean; uniform by default. The prescribed model gives the identity.
        """
        dx, reg = self._dx10, self._reg10
        weight = np.ones_like(dx) if weight is None else weight
        n = self.n_regions
        out = np.zeros((n, n))
        for j in range(n):
            n_iso = (reg == j).astype(float)
            if self.s:
                r = self.membrane_resultants(*self._ip10.strains(self.u_region[j]))
                n_iso = n_iso + 0.5 * (r[0] + r[1])
            for i in range(n):
                w = dx * weight * (reg == i)
                out[i, j] = (w @ n_iso) / w.sum()
        return out
