"""Assembled, material-free plate operators on a trimer mesh, cached on disk.

Building the Argyris basis costs about a millisecond per triangle in
scikit-fem, so everything later studies need from it is assembled once, with
unit coefficients, and stored under ``$CHIRAL_PLATES_CACHE`` (default
``~/.cache/chiral-plates``) keyed by the mesh's content hash:

* ``mass``: ∫ u v
* ``hessian``, ``laplacian``: the two parts of the bending form
* ``geometric[j]``: ∫_{region j} ∇u · ∇v (unit tension in region j)
* ``clamp``: T, full dofs = T · free coordinates (exact clamping)
* ``centroid_probe``: w at the three region centroids
* ``vertex_dofs``: the dof holding w at each mesh vertex
* ``grad_x``, ``grad_y``: ∂w/∂x, ∂w/∂y at every quadrature point (the nonlinear terms),
  with ``point_dx`` (weights × |det J|) and ``point_region``
"""
from __future__ import annotations

import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
from scipy import sparse

from meshes.io import TrimerMesh
from runfiles.cache import UNREADABLE, cache_dir, store_npz

from .clamp import clamp_transform
from .material import Material, Prestress
from .pointwise import field_at_points, point_weights

INTORDER = 10  # exact for the quintic mass form on straight triangles
CACHE_VERSION = 3


def argyris_basis(tm: TrimerMesh, intorder: int = INTORDER):
    """A fresh Argyris basis on the mesh (the element caches per-mesh data on itself)."""
    from skfem import Basis

    from .argyris import ElementTriArgyrisLocal

    return Basis(tm.mesh, ElementTriArgyrisLocal(), intorder=intorder)


@dataclass
class PlateOperators:
    """Unit-coefficient operators of the clamped Argyris plate on one mesh."""

    trimesh: TrimerMesh
    matrices: dict
    arrays: dict
    assembly_s: float = 0.0
    from_cache: bool = False
    _basis: object = field(default=None, repr=False)

    @property
    def vertex_dofs(self) -> np.ndarray:
        """The dof holding w at each mesh vertex."""
        return self.arrays["vertex_dofs"]

    @property
    def n_dofs(self) -> int:
        """Number of Argyris dofs."""
        return self.matrices["clamp"].shape[0]

    @property
    def n_free(self) -> int:
        """Number of free (clamped-space) coordinates."""
        return self.matrices["clamp"].shape[1]

    @property
    def clamp(self) -> sparse.csr_matrix:
        """T: full dofs = T · free coordinates."""
        return self.matrices["clamp"]

    @property
    def basis(self):
        """The Argyris basis (built on first use; not needed by the eigen study)."""
        if self._basis is None:
            self._basis = argyris_basis(self.trimesh)
        return self._basis

    def mass_matrix(self, material: Material) -> sparse.csr_matrix:
        """M = ρh ∫ u v (full dofs)."""
        return material.areal_density * self.matrices["mass"]

    def bending_matrix(self, material: Material) -> sparse.csr_matrix:
        """K_b = D[(1 − ν)∫∇∇u:∇∇v + ν∫ΔuΔv] (full dofs)."""
        from .forms import bending_stiffness_matrix   # scikit-fem's forms: on use only

        return bending_stiffness_matrix(self.matrices["hessian"], self.matrices["laplacian"],
                                        material.bending_stiffness, material.poisson_ratio)

    def tension_matrix(self, material: Material, prestress: Prestress) -> sparse.csr_matrix:
        """Σ_j N0_j ∫_j ∇u·∇v: the linear stiffness of the prestress."""
        n0 = prestress.resultants(material, self.trimesh.n_regions)
        return sum(n0[j] * self.matrices[f"geometric_{j}"] for j in range(len(n0)))

    def stiffness_matrix(self, material: Material, prestress: Prestress) -> sparse.csr_matrix:
        """K_b + the prestress stiffness: the eigen study's operator."""
        return self.bending_matrix(material) + self.tension_matrix(material, prestress)

    @cached_property
    def centroid_probe(self) -> sparse.csr_matrix:
        """w at the region centroids (one row per region)."""
        return self.matrices["centroid_probe"]


def region_indicator(tm: TrimerMesh, basis, j: int) -> np.ndarray:
    """χ_j at the quadrature points of ``basis`` (elements × points): 1 in region j."""
    return np.repeat((tm.region == j).astype(float)[:, None], basis.X.shape[1], axis=1)


def assemble_operators(tm: TrimerMesh) -> PlateOperators:
    """Assemble every unit operator on ``tm`` (no cache)."""
    from . import forms

    t0 = time.perf_counter()
    basis = argyris_basis(tm)
    mats = {
        "mass": forms.mass.assemble(basis),
        "hessian": forms.hessian_product.assemble(basis),
        "laplacian": forms.laplacian_product.assemble(basis),
    }
    nqp = basis.X.shape[1]
    for j in range(tm.n_regions):
        mats[f"geometric_{j}"] = forms.geometric_stiffness.assemble(
            basis, chi=region_indicator(tm, basis, j))
    mats["clamp"] = clamp_transform(basis, tm.clamped_facets)
    mats["centroid_probe"] = basis.probes(tm.centroids_um.T)
    mats["grad_x"] = field_at_points(basis, lambda f: f.grad[0])
    mats["grad_y"] = field_at_points(basis, lambda f: f.grad[1])
    mats = {k: sparse.csr_matrix(v) for k, v in mats.items()}
    arrays = {"vertex_dofs": basis.nodal_dofs[0].copy(), "point_dx": point_weights(basis),
              "point_region": np.repeat(tm.region, nqp)}
    return PlateOperators(tm, mats, arrays, time.perf_counter() - t0, False, basis)


class _CachedArrays(Mapping):
    """The sparse (``name.data/indices/indptr/shape``) or the dense arrays of an open cache
    file, each read on first use: a modal command on a cached plate reads 2 of the
    operators' 14 (the file stays open while the mapping lives)."""

    def __init__(self, data, sparse_kind: bool):
        self._data, self._sparse, self._read = data, sparse_kind, {}
        self._names = sorted({k.split(".")[0] for k in data.files if k.endswith(".indptr")}
                             if sparse_kind else {k for k in data.files if "." not in k})

    def __getitem__(self, name):
        if name not in self._read:
            if name not in self._names:
                raise KeyError(name)
            d = self._data
            self._read[name] = sparse.csr_matrix(
                (d[f"{name}.data"], d[f"{name}.indices"], d[f"{name}.indptr"]),
                shape=tuple(d[f"{name}.shape"])) if self._sparse else d[name]
        return self._read[name]

    def __iter__(self):
        return iter(self._names)

    def __len__(self):
        return len(self._names)


def _load_npz(path: Path) -> tuple[Mapping, Mapping] | None:
    """Sparse and dense arrays of a cache file (read as they are used), or None where its
    index is unreadable (a truncated or foreign file)."""
    try:
        data = np.load(path)
        return _CachedArrays(data, True), _CachedArrays(data, False)
    except UNREADABLE:
        return None  # unreadable cache entry: rebuilt by the caller


def _store_npz(path: Path, mats: dict, dense: dict) -> None:
    arrays = dict(dense)
    for k, m in mats.items():
        arrays.update({f"{k}.data": m.data, f"{k}.indices": m.indices,
                       f"{k}.indptr": m.indptr, f"{k}.shape": np.array(m.shape)})
    store_npz(path, arrays)


def cached(tm: TrimerMesh, tag: str, build, use_cache: bool = True):
    """``build() -> (sparse dict, dense dict)``, memoised on disk per mesh and ``tag``."""
    path = cache_dir() / f"{tag}-v{CACHE_VERSION}-{tm.key}.npz"
    if use_cache and path.exists():
        hit = _load_npz(path)
        if hit is not None:
            return hit[0], hit[1], True
        # truncated or foreign: discard it, so it cannot break every later run on this mesh
        print(f"chiral-plates: discarded unreadable cache entry {path.name}; rebuilding it",
              file=sys.stderr)
        path.unlink(missing_ok=True)
    mats, dense = build()
    if use_cache:
        _store_npz(path, mats, dense)
    return mats, dense, False


def plate_operators(tm: TrimerMesh, use_cache: bool = True) -> PlateOperators:
    """Operators on ``tm``, from the on-disk cache when present (else assembled and stored)."""
    t0 = time.perf_counter()
    built = {}

    def build():
        built["ops"] = assemble_operators(tm)
        return built["ops"].matrices, built["ops"].arrays
    mats, arrays, hit = cached(tm, "operators", build, use_cache)
    if not hit:
        return built["ops"]
    return PlateOperators(tm, mats, arrays, time.perf_counter() - t0, True)


def pointwise_gradients(tm: TrimerMesh, intorder: int, use_cache: bool = True) -> dict:
    """∂w/∂x, ∂w/∂y maps and point weights on a (cheaper) quadrature of order ``intorder``.

    The nonlinear membrane terms are evaluated on these points; the linear ones use
    the exact matrices of :func:`plate_operators`.
    """
    def build():
        basis = argyris_basis(tm, intorder)
        nqp = basis.X.shape[1]
        return ({"grad_x": field_at_points(basis, lambda f: f.grad[0]),
                 "grad_y": field_at_points(basis, lambda f: f.grad[1])},
                {"point_dx": point_weights(basis), "point_region": np.repeat(tm.region, nqp)})
    mats, dense, _ = cached(tm, f"pointwise{intorder}", build, use_cache)
    return {**mats, **dense}
