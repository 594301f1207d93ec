"""Prestressed eigenfrequency study of the clamped trimer plate.

Solves (K_b + K_σ) φ = ω² M φ on the exactly clamped Argyris space by
shift-invert Lanczos (paper: Fig. ``fig:comsol``(b), Appendix ``app:comsol``).

Mode indices count from 0: mode 0 is the in-phase mode (ω0), modes 1, 2 the
near-degenerate travelling pair (ω1, the paper's "second and third"), mode 3 the
next, well separated one. The eigensolver returns an arbitrary rotation of the
pair; this study rotates it canonically (mode 1 symmetric about the mirror axis
through region 0, mode 2 antisymmetric), and builds the chiral basis: the
counter-clockwise (ccw) and clockwise (cw) travelling modes, complex, whose
centroid phases step by −2π/3 (ccw) or +2π/3 (cw) from region j to j+1. The ccw
mode is the one the modulation of eq:stressmod amplifies (see
:mod:`meshes.geometry` for the numbering).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse.linalg import eigsh

from meshes.io import TrimerMesh

from .material import Material, Prestress
from .operators import PlateOperators, plate_operators
from .units import rad_per_us_to_mhz



def region_patterns(n: int) -> dict:
    """Centroid patterns of the first travelling pair on a ring of ``n`` regions: ``ccw``
    e^{−2πij/N}, and its cosine (mirror-symmetric about region 0's axis) and sine parts,
    normalised (for N = 3: (2, −1, −1)/√6 and (0, 1, −1)/√2)."""
    th = 2 * np.pi * np.arange(n) / n
    return {"ccw": np.exp(-1j * th), "symmetric": np.cos(th) / np.linalg.norm(np.cos(th)),
            "antisymmetric": np.sin(th) / np.linalg.norm(np.sin(th))}


@dataclass
class EigenResult:
    """Outcome of :func:`eigen_study`.

    Attributes
    ----------
    omega_rad_per_us
        Angular eigenfrequencies, ascending (rad/µs).
    modes
        Real mode shapes on the full Argyris dof vector, shape (n_dofs, n), each
        M-orthonormal (M in pg: ∫ρh φ² = 1 pg).
    chiral_modes
        ``{"ccw": ψ, "cw": ψ}``, complex combinations of modes 1 and 2, M-normalised.
    """

    omega_rad_per_us: np.ndarray
    modes: np.ndarray
    chiral_modes: dict
    operators: PlateOperators = field(repr=False)
    material: Material = field(default_factory=Material)
    prestress: Prestress = field(default_factory=Prestress)
    solve_s: float = 0.0

    @property
    def f_MHz(self) -> np.ndarray:
        """Ordinary frequencies (MHz)."""
        return rad_per_us_to_mhz(self.omega_rad_per_us)

    @property
    def degenerate_split(self) -> float:
        """(ω2 − ω1) / ω1, the relative split of the travelling pair."""
        w = self.omega_rad_per_us
        return float((w[2] - w[1]) / w[1])

    def centroid_values(self, vector: np.ndarray) -> np.ndarray:
        """w at the three region centroids for dof vector(s)."""
        return self.operators.centroid_probe @ vector

    def vertex_values(self, vector: np.ndarray) -> np.ndarray:
        """w at the mesh vertices (Argyris vertex value dofs)."""
        return vector[self.operators.vertex_dofs]

    def chiral_phase_steps(self, which: str = "ccw") -> np.ndarray:
        """Phase differences arg(ψ_{j+1}/ψ_j) at the centroids, j = 0, 1, 2 (wrapping), rad."""
        c = self.centroid_values(self.chiral_modes[which])
        return np.angle(np.roll(c, -1) / c)

    def summary(self) -> dict:
        """The JSON of ``chiral-plates modes``."""
        ops = self.operators
        return {
            "omega_rad_per_us": [float(w) for w in self.omega_rad_per_us],
            "f_MHz": [float(f) for f in self.f_MHz],
            "omega1_over_omega0": float(self.omega_rad_per_us[1] / self.omega_rad_per_us[0]),
            "degenerate_split": self.degenerate_split,
            "ccw_phase_steps_rad": [float(p) for p in self.chiral_phase_steps("ccw")],
            "mesh": {"name": ops.trimesh.name, "triangles": ops.trimesh.n_triangles,
                     "dofs": ops.n_dofs, "free_dofs": ops.n_free},
            "assembly_s": ops.assembly_s,
            "operators_from_cache": ops.from_cache,
            "solve_s": self.solve_s,
        }


def lowest_modes(stiffness, mass, transform, n: int):
    """Lowest ``n`` eigenpairs of K φ = ω² M φ on the range of ``transform`` (x = T y).

    K and M are full-dof sparse matrices; K must be positive definite on the
    constrained space, so the shift-invert at 0 is safe and finds the lowest
    modes. Returns (ω² ascending, modes on the full dof vector, M-orthonormal).
    """
    k = (transform.T @ stiffness @ transform).tocsc()
    m = (transform.T @ mass @ transform).tocsc()
    if not 0 < n < k.shape[0] - 1:
        raise ValueError(f"asked for {n} modes of a space of {k.shape[0]} coordinates")
    # a fixed start vector: the same modes (and runs) in every process, to round-off
    v0 = np.random.default_rng(0).standard_normal(k.shape[0])
    lam, vec = eigsh(k, k=n, M=m, sigma=0.0, which="LM", v0=v0)
    order = np.argsort(lam)
    return lam[order], transform @ vec[:, order]


def canonical_pair(pair: np.ndarray, probe) -> tuple[np.ndarray, dict]:
    """Canonical rotation of the travelling pair (mode 1 mirror-symmetric about region
    0's axis, mode 2 antisymmetric) and its chiral combinations ``ccw`` and ``cw``."""
    c = probe @ pair  # (regions, 2) centroid values
    pat = region_patterns(c.shape[0])
    a_sym = np.linalg.lstsq(c, pat["symmetric"], rcond=None)[0]
    a_sym /= np.linalg.norm(a_sym)
    a_anti = np.array([-a_sym[1], a_sym[0]])
    if (c @ a_anti) @ pat["antisymmetric"] < 0:
        a_anti = -a_anti
    sym, anti = pair @ a_sym, pair @ a_anti
    chiral = {}
    for name, pattern in (("ccw", pat["ccw"]), ("cw", pat["ccw"].conj())):
        cs = np.column_stack([probe @ sym, probe @ anti])
        a = np.linalg.lstsq(cs.astype(complex), pattern, rcond=None)[0]
        a /= np.linalg.norm(a)
        chiral[name] = sym * a[0] + anti * a[1]
    return np.column_stack([sym, anti]), chiral


def eigen_study(trimesh: TrimerMesh, n: int = 6, material: Material = Material(),
                prestress: Prestress = Prestress(), operators: PlateOperators | None = None
                ) -> EigenResult:
    """Lowest ``n`` prestressed eigenmodes of the clamped plate (shift-invert at 0).

    Parameters
    ----------
    trimesh
        The mesh (see :func:`meshes.load_mesh`).
    n
        Number of modes, at least 3.
    material, prestress
        Plate material and per-region prestress.
    operators
        Pre-assembled operators (else taken from the cache or assembled).
    """
    if n < 3:
        raise ValueError(f"need at least 3 modes for the trimer (got n = {n})")
    ops = operators or plate_operators(trimesh)
    t0 = time.perf_counter()
    lam, modes = lowest_modes(ops.stiffness_matrix(material, prestress),
                              ops.mass_matrix(material), ops.clamp, n)
    probe = ops.centroid_probe
    # sign convention: the largest centroid value of each mode is positive
    for i in range(n):
        c = probe @ modes[:, i]
        if c[np.argmax(np.abs(c))] < 0:
            modes[:, i] *= -1
    modes[:, 1:3], chiral = canonical_pair(modes[:, 1:3], probe)
    solve_s = time.perf_counter() - t0
    return EigenResult(np.sqrt(lam), modes, chiral, ops, material, prestress, solve_s)
