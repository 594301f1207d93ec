"""Prestressed eigenfrequency study of a clamped ring plate (the trimer: N = 3).

Solves (K_b + K_σ) φ = ω² M φ on the exactly clamped Argyris space by
shift-invert Lanczos (paper: Fig. ``fig:comsol``(b), Appendix ``app:comsol``).

Mode indices count from 0 in ascending frequency; mode 0 is the in-phase mode (ω0).
Each mode is labelled by its C_N symmetry: the rotation 𝓡 by one region acts on a
degenerate pair (a doublet) as the rotation by 2πm/N, on a singlet as ±1 (m = 0 or
N/2) (:func:`symmetry_labels`, from the mesh's exact vertex permutation). The pumped
doublet is the lowest one labelled m = (N − 1)/2 (:func:`dynamics.ring.pumped_doublet`;
for the trimer modes 1, 2, the paper's "second and third", ω1). The eigensolver
returns an arbitrary rotation of that pair; this study rotates it canonically (its
first mode symmetric about the mirror axis through region 0, its second antisymmetric),
and builds the chiral basis: the counter-clockwise (ccw) and clockwise (cw) travelling
modes, complex, whose centroid phases step by −2πm/N (ccw) or +2πm/N (cw) from region
j to j+1. The ccw mode is the one the modulation of eq:stressmod amplifies (see
:mod:`meshes.geometry` for the numbering). An even ring has no pumped doublet
(``pumped`` is None): its modes are labelled, its pumped runs refused.
"""
from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse.linalg import eigsh

from dynamics.ring import pumped_doublet
from meshes.io import TrimerMesh

from .material import Material, Prestress
from .operators import PlateOperators, cached, plate_operators
from .units import rad_per_us_to_mhz



def region_patterns(n: int, m: int = 1) -> dict:
    """Centroid patterns of the doublet m on a ring of ``n`` regions: ``ccw``
    e^{−2πimj/N}, and its cosine (mirror-symmetric about region 0's axis) and sine parts,
    normalised (for N = 3, m = 1: (2, −1, −1)/√6 and (0, 1, −1)/√2)."""
    th = 2 * np.pi * m * np.arange(n) / n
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
        ``{"ccw": ψ, "cw": ψ}``, complex combinations of the pumped doublet's modes,
        M-normalised (empty for an even ring).
    labels
        The C_N label m of each mode (None for the last modes where their doublet's
        partner was not computed).
    pumped
        The indices (i, i + 1) of the pumped doublet, or None (an even ring).
    """

    omega_rad_per_us: np.ndarray
    modes: np.ndarray
    chiral_modes: dict
    operators: PlateOperators = field(repr=False)
    material: Material = field(default_factory=Material)
    prestress: Prestress = field(default_factory=Prestress)
    solve_s: float = 0.0
    labels: tuple = ()
    pumped: tuple | None = (1, 2)

    @property
    def n_regions(self) -> int:
        """N, the ring's resonators."""
        return self.operators.trimesh.n_regions

    @property
    def pumped_pair(self) -> tuple:
        """``pumped``, or a ValueError naming why an even ring has none."""
        if self.pumped is None:
            pumped_doublet(self.n_regions)      # raises with the reason
        return self.pumped

    @property
    def omega_pumped(self) -> float:
        """ω1: the pumped doublet's angular frequency (rad/µs)."""
        return float(self.omega_rad_per_us[self.pumped_pair[0]])

    @property
    def f_MHz(self) -> np.ndarray:
        """Ordinary frequencies (MHz)."""
        return rad_per_us_to_mhz(self.omega_rad_per_us)

    @property
    def degenerate_split(self) -> float:
        """The relative split of the pumped doublet's two frequencies."""
        w, (i, j) = self.omega_rad_per_us, self.pumped_pair
        return float((w[j] - w[i]) / w[i])

    def centroid_values(self, vector: np.ndarray) -> np.ndarray:
        """w at the N region centroids for dof vector(s)."""
        return self.operators.centroid_probe @ vector

    def vertex_values(self, vector: np.ndarray) -> np.ndarray:
        """w at the mesh vertices (Argyris vertex value dofs)."""
        return vector[self.operators.vertex_dofs]

    def chiral_phase_steps(self, which: str = "ccw") -> np.ndarray:
        """Phase differences arg(ψ_{j+1}/ψ_j) at the centroids, j = 0 … N−1 (wrapping), rad."""
        c = self.centroid_values(self.chiral_modes[which])
        return np.angle(np.roll(c, -1) / c)

    def summary(self) -> dict:
        """The JSON of ``chiral-plates modes``."""
        ops = self.operators
        out = {
            "omega_rad_per_us": [float(w) for w in self.omega_rad_per_us],
            "f_MHz": [float(f) for f in self.f_MHz],
            "resonators": self.n_regions,
            "symmetry_m": list(self.labels),
            "pumped_doublet": None,
            "mesh": {"name": ops.trimesh.name, "triangles": ops.trimesh.n_triangles,
                     "dofs": ops.n_dofs, "free_dofs": ops.n_free},
            "assembly_s": ops.assembly_s,
            "operators_from_cache": ops.from_cache,
            "solve_s": self.solve_s,
        }
        if self.pumped is not None:
            out.update(
                omega1_over_omega0=self.omega_pumped / float(self.omega_rad_per_us[0]),
                degenerate_split=self.degenerate_split,
                ccw_phase_steps_rad=[float(p) for p in self.chiral_phase_steps("ccw")],
                pumped_doublet={"m": int(self.labels[self.pumped[0]]),
                                "modes": [int(i) for i in self.pumped],
                                "omega_rad_per_us": self.omega_pumped})
        return out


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


def rotation_permutation(trimesh: TrimerMesh) -> np.ndarray:
    """π with R x_i = x_{π(i)} for the mesh vertices, R the rotation by +2π/N (region j
    onto region j+1): (𝓡w)(x_i) = w(R x_i) = w(x_{π(i)}). ValueError where the mesh is
    not symmetric under it."""
    from scipy.spatial import cKDTree

    a = 2 * np.pi / trimesh.n_regions
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    p = trimesh.points
    dist, perm = cKDTree(p.T).query((rot @ p).T)
    if dist.max() > 1e-9 * trimesh.geometry.side_um:
        raise ValueError("the mesh is not symmetric under the rotation by one region")
    return perm


def rotation_in_span(vertex_values: np.ndarray, perm: np.ndarray) -> tuple:
    """(R, misfit): the matrix of the rotation 𝓡 on the span of the columns of
    ``vertex_values`` (V R ≈ V[π], least squares) and how far that span is from closed
    under it (max |V R − V[π]| over max |V|)."""
    v = vertex_values
    r = np.linalg.lstsq(v, v[perm], rcond=None)[0]
    return r, float(np.abs(v @ r - v[perm]).max() / np.abs(v).max())


CLOSED_SPAN = 1e-8
"""A basis whose span misses closure under 𝓡 by at most this (:func:`rotation_in_span`'s
misfit) is rotation-invariant: a degenerate pair is not cut (the modal basis misses by
2e-13 on the symmetric meshes, docs/steady.md)."""


def rotation_on_basis(operators: PlateOperators, phi: np.ndarray) -> tuple:
    """(R, misfit) of 𝓡 on the span of ``phi`` (columns in free coordinates: 𝓡Φ ≈ ΦR),
    from their vertex values (:func:`rotation_in_span`); the span is rotation-invariant
    where the misfit is at most :data:`CLOSED_SPAN`."""
    return rotation_in_span(operators.clamp[operators.vertex_dofs] @ phi,
                            rotation_permutation(operators.trimesh))


DEGENERATE = 1e-7
"""Relative frequency gap below which modes form one cluster (a doublet is degenerate to
~1e-12 on the exactly symmetric meshes; distinct modes lie ≥ 1e-4 apart)."""


def symmetry_labels(vertex_values: np.ndarray, omega: np.ndarray, perm: np.ndarray,
                    n_regions: int) -> list:
    """The C_N label m of each mode: the eigenvalues e^{±2πim/N} of the rotation 𝓡
    (vertex permutation ``perm``) on each cluster of degenerate modes (columns of
    ``vertex_values``); None where the cluster is not closed under 𝓡 (its partner lies
    above the computed modes)."""
    labels, i, n = [], 0, len(omega)
    while i < n:
        j = i + 1
        while j < n and omega[j] - omega[j - 1] < DEGENERATE * omega[j - 1]:
            j += 1
        r, misfit = rotation_in_span(vertex_values[:, i:j], perm)
        if misfit > 1e-6:
            labels += [None] * (j - i)
        else:
            angles = np.abs(np.angle(np.linalg.eigvals(r)))
            labels += sorted(int(round(a * n_regions / (2 * np.pi))) for a in angles)
        i = j
    return labels


def centroid_labels(centroid_values: np.ndarray) -> list:
    """The C_N label of each mode from its centroid pattern alone (columns of the N
    centroid values): the m ≤ N/2 of its largest discrete Fourier component. For a mesh
    that is not exactly symmetric (perturbed, imported), where :func:`symmetry_labels`
    has no vertex permutation to work with."""
    n = centroid_values.shape[0]
    power = np.abs(np.fft.fft(centroid_values, axis=0))[: n // 2 + 1]
    return [int(m) for m in np.argmax(power, axis=0)]


def pumped_indices(labels: list, n_regions: int) -> tuple | None:
    """(i, i + 1) of the lowest doublet labelled m = (N − 1)/2, or None for an even ring;
    ValueError where no computed doublet carries it."""
    if n_regions % 2 == 0:
        return None
    m = pumped_doublet(n_regions)
    for i in range(len(labels) - 1):
        if labels[i] == labels[i + 1] == m:
            return i, i + 1
    raise ValueError(f"the pumped doublet m = {m} of the ring of {n_regions} is not among the "
                     f"lowest {len(labels)} modes (labels {labels}): ask for more modes")


def canonical_pair(pair: np.ndarray, probe, m: int = 1) -> tuple[np.ndarray, dict]:
    """Canonical rotation of the doublet m (its first mode mirror-symmetric about region
    0's axis, its second antisymmetric) and its chiral combinations ``ccw`` and ``cw``."""
    c = probe @ pair  # (regions, 2) centroid values
    pat = region_patterns(c.shape[0], m)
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
                prestress: Prestress = Prestress(), operators: PlateOperators | None = None,
                use_cache: bool = True) -> EigenResult:
    """Lowest ``n`` prestressed eigenmodes of the clamped plate (shift-invert at 0).

    Parameters
    ----------
    trimesh
        The mesh (see :func:`meshes.load_mesh`).
    n
        Number of modes, at least 3 and enough to hold the pumped doublet.
    material, prestress
        Plate material and per-region prestress.
    operators
        Pre-assembled operators (else taken from the cache or assembled).
    use_cache
        Take the eigenpairs from the on-disk cache, per mesh, material, prestress and n
        (0.9 s of shift-invert Lanczos on `paper` a study; the Lanczos start is fixed, so
        a stored study is the one a fresh solve returns).
    """
    if n < 3:
        raise ValueError(f"need at least 3 modes for the trimer (got n = {n})")
    ops = operators or plate_operators(trimesh)
    t0 = time.perf_counter()
    key = json.dumps([material.to_dict(), prestress.to_dict(), n], sort_keys=True)

    def solve():
        lam, modes = lowest_modes(ops.stiffness_matrix(material, prestress),
                                  ops.mass_matrix(material), ops.clamp, n)
        return {}, {"lam": lam, "modes": modes}
    _, pairs, _ = cached(trimesh, "eigen-" + hashlib.sha256(key.encode()).hexdigest()[:12],
                         solve, use_cache)
    lam, modes = pairs["lam"], pairs["modes"].copy()
    probe = ops.centroid_probe
    # sign convention: the largest centroid value of each mode is positive
    for i in range(n):
        c = probe @ modes[:, i]
        if c[np.argmax(np.abs(c))] < 0:
            modes[:, i] *= -1
    omega = np.sqrt(lam)
    n_regions = trimesh.n_regions
    try:
        labels = symmetry_labels(modes[ops.vertex_dofs], omega, rotation_permutation(trimesh),
                                 n_regions)
    except ValueError:         # not an exactly symmetric mesh
        labels = centroid_labels(probe @ modes)
    pumped, chiral = pumped_indices(labels, n_regions), {}
    if pumped is not None:
        i, j = pumped
        modes[:, i:j + 1], chiral = canonical_pair(modes[:, i:j + 1], probe, labels[i])
    solve_s = time.perf_counter() - t0
    return EigenResult(omega, modes, chiral, ops, material, prestress, solve_s,
                       tuple(labels), pumped)
