"""Mesh files: write and read through meshio; yield a scikit-fem ``MeshTri`` with tags.

A mesh is stored as ``NAME.vtu`` (triangles with a ``region`` cell field and the
tagged boundary/interface lines, so ParaView shows everything) and ``NAME.json``
(the geometry and grading that made it). Region and boundary tags are always
recomputed from the geometry on loading, never taken from gmsh's entity numbers.
"""
from __future__ import annotations

import contextlib
import hashlib
import io
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from runfiles import atomic_write
from runfiles.cache import UNREADABLE, cache_dir, store, store_npz

from .generate import PRESETS, MeshSpec, symmetric_mesh_arrays
from .geometry import GeometryError, RingGeometry

PRESET_DIR = Path(__file__).parent / "presets"
BOUNDARY_TAGS = {"outer": 1, "inner": 2, "interface": 3}


@dataclass
class TrimerMesh:
    """A triangle mesh of a ring plate (the trimer) with its region and boundary tags.

    Attributes
    ----------
    points
        Vertex coordinates (2, vertices), µm.
    triangles
        Vertex indices (3, triangles), each column sorted (as scikit-fem keeps them).
    region
        Region index 0 … N−1 of every triangle.
    geometry
        The :class:`RingGeometry` it was made for.
    spec
        The :class:`MeshSpec` that generated it, when known.
    name
        Preset name or file stem.
    mesh
        ``skfem.MeshTri`` with named boundaries ``outer``, ``inner`` (clamped) and
        ``interface`` (the cuts, interior facets), built and tagged on first use: a
        command on cached operators never needs it (nor scikit-fem's import).
    """

    points: np.ndarray
    triangles: np.ndarray
    region: np.ndarray
    geometry: RingGeometry
    spec: MeshSpec | None = None
    name: str = "custom"
    _key: str | None = field(default=None, repr=False)
    _mesh: object = field(default=None, repr=False)

    @property
    def mesh(self):
        """The tagged ``skfem.MeshTri`` (:func:`tagged_mesh`); GeometryError where its
        boundary is not the geometry's."""
        if self._mesh is None:
            self._mesh = tagged_mesh(self.points, self.triangles, self.region, self.geometry)
        return self._mesh

    @property
    def n_triangles(self) -> int:
        """Number of triangles."""
        return int(self.triangles.shape[1])

    @property
    def n_regions(self) -> int:
        """Number of resonator regions (pumped with phases 2πj/N)."""
        return self.geometry.n_regions

    @property
    def centroids_um(self) -> np.ndarray:
        """Region centroids (probe points), shape (N, 2), µm."""
        return self.geometry.region_centroids

    @property
    def clamped_facets(self) -> np.ndarray:
        """Facets of the outer and inner (hole) edges, both clamped."""
        return np.concatenate([self.mesh.boundaries["outer"], self.mesh.boundaries["inner"]])

    @property
    def key(self) -> str:
        """Content hash of the node coordinates and connectivity (cache key)."""
        if self._key is None:
            h = hashlib.sha256()
            h.update(np.ascontiguousarray(self.points).tobytes())
            h.update(np.ascontiguousarray(self.triangles).tobytes())
            self._key = h.hexdigest()[:16]
        return self._key

    def info(self) -> dict:
        """Name, size and content key."""
        return {"name": self.name, "triangles": self.n_triangles,
                "vertices": int(self.points.shape[1]), "key": self.key}


def from_arrays(points: np.ndarray, triangles: np.ndarray, geometry: RingGeometry,
                spec: MeshSpec | None = None, name: str = "custom") -> TrimerMesh:
    """Build a :class:`TrimerMesh` of vertices (n, 2) and triangles (m, 3), its regions
    tagged from the geometry (the boundaries with its ``mesh``, on first use)."""
    # the arrays as skfem.MeshTri holds them (float64 (2, n); int32 (3, m), each column
    # sorted), so that the content key is the same with or without the mesh built
    p = np.ascontiguousarray(np.asarray(points, float).T)
    t = np.ascontiguousarray(np.sort(np.asarray(triangles).T, axis=0), dtype=np.int32)
    region = geometry.region_of(p[:, t].mean(axis=1))
    tm = TrimerMesh(points=p, triangles=t, region=region, geometry=geometry, spec=spec,
                    name=name)
    _check_boundary(tm)
    return tm


def _check_boundary(tm: TrimerMesh) -> None:
    """GeometryError unless the mesh's boundary is its geometry's (:func:`tagged_mesh`),
    checked once per mesh and geometry: a memo in the cache (``meshes/fits-HASH``) spares
    a later command the scikit-fem mesh. Cached operators are keyed by the cells alone,
    so a file whose sidecar names another plate must fail here, not at their assembly."""
    digest = hashlib.sha256(json.dumps([tm.key, tm.geometry.to_dict()], sort_keys=True)
                            .encode()).hexdigest()
    memo = cache_dir() / "meshes" / f"fits-{digest[:16]}"
    if memo.exists():
        return
    tm.mesh                                 # builds and tags it, or raises GeometryError
    store(memo, lambda tmp: Path(tmp).write_text(tm.key))


def tagged_mesh(p: np.ndarray, t: np.ndarray, region: np.ndarray, geometry: RingGeometry):
    """``skfem.MeshTri`` of (p, t) with the boundaries ``outer``, ``inner`` and
    ``interface`` tagged from the geometry; GeometryError where the boundary is not its."""
    from skfem import MeshTri

    mesh = MeshTri(p.copy(), t.copy())
    facets = mesh.facets
    mid = mesh.p[:, facets].mean(axis=1)
    boundary = mesh.boundary_facets()
    # outer edges: lines at distance inradius from the origin with normals on the cut
    # angles (30°, 150°, 270° for the trimer); the hole's edges face the regions' centre
    # angles 90° + 360°·j/N
    def unit(angles):
        return np.array([[np.cos(np.deg2rad(a)), np.sin(np.deg2rad(a))] for a in angles])
    normals = unit(geometry.edge_normal_angles_deg)
    hole_normals = unit(90 + 360 * np.arange(geometry.n_regions) / geometry.n_regions)
    dist_outer = np.min(np.abs(normals @ mid[:, boundary] - geometry.outer_inradius_um), axis=0)
    tol = 1e-6 * geometry.side_um
    outer = boundary[dist_outer < tol]
    dist_inner = np.min(np.abs(hole_normals @ mid[:, boundary] - geometry.hole_inradius_um),
                        axis=0)
    inner = boundary[dist_inner < tol]
    if len(outer) + len(inner) != len(boundary):
        raise GeometryError("mesh boundary does not match the plate geometry "
                            f"(side {geometry.side_um} µm, hole {geometry.hole_side_um} µm)")
    interior = np.setdiff1d(np.arange(facets.shape[1]), boundary)
    f2t = mesh.f2t[:, interior]
    interface = interior[region[f2t[0]] != region[f2t[1]]]
    return mesh.with_boundaries({"outer": outer, "inner": inner, "interface": interface})


def generate_mesh(spec: MeshSpec | str = "paper") -> TrimerMesh:
    """Generate a mesh with gmsh (``spec`` a :class:`MeshSpec` or a preset name)."""
    name = "custom"
    if isinstance(spec, str):
        name, spec = spec, PRESETS[spec]
    points, triangles = symmetric_mesh_arrays(spec)
    return from_arrays(points, triangles, spec.geometry, spec, name)


def _gmsh_version() -> str | None:
    try:
        import gmsh
    except ImportError:
        return None
    return gmsh.__version__


def save_mesh(tm: TrimerMesh, path: str | Path) -> Path:
    """Write ``path`` (.vtu, readable by ParaView and meshio) and its ``.json`` sidecar."""
    import meshio

    path = Path(path).with_suffix(".vtu")
    m = tm.mesh
    lines, tags = [], []
    for name, tag in BOUNDARY_TAGS.items():
        lines.append(m.facets[:, m.boundaries[name]].T)
        tags.append(np.full(len(m.boundaries[name]), tag))
    lines, tags = np.concatenate(lines), np.concatenate(tags)
    points = np.column_stack([m.p.T, np.zeros(m.p.shape[1])])
    out = meshio.Mesh(points, [("triangle", m.t.T), ("line", lines)],
                      cell_data={"region": [tm.region, np.full(len(lines), -1)],
                                 "boundary": [np.zeros(m.t.shape[1], int), tags]})
    atomic_write(path, lambda tmp: meshio.write(tmp, out, file_format="vtu"))
    meta = {"geometry": tm.geometry.to_dict(), "spec": tm.spec.to_dict() if tm.spec else None,
            "triangles": tm.n_triangles, "vertices": int(m.p.shape[1]),
            "boundary_tags": BOUNDARY_TAGS, "units": "µm", "gmsh_version": _gmsh_version()}
    atomic_write(path.with_suffix(".json"),
                 lambda tmp: Path(tmp).write_text(json.dumps(meta, indent=2)))
    return path


def preset_path(name: str) -> Path:
    """The committed .vtu of preset ``name``."""
    return PRESET_DIR / f"{name}.vtu"


READ_VERSION = 1
"""Version of the parsed-mesh memo (:func:`_read_cells`)."""


def _read_cells(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(points (n, 2) in µm, triangles (m, 3)) of a mesh file: meshio's read, memoised in
    the cache per file content and suffix (``meshes/read-HASH.npz``), so that a command
    on a mesh read before never imports meshio (0.1 s of a 1 s modal command)."""
    data = path.read_bytes()
    digest = hashlib.sha256(data + f"|{path.suffix}|{READ_VERSION}".encode()).hexdigest()
    memo = cache_dir() / "meshes" / f"read-{digest[:16]}.npz"
    try:
        with np.load(memo) as cells:
            return cells["points"], cells["triangles"]
    except UNREADABLE:
        pass    # not read before (or an unreadable memo): read it
    import meshio

    said = io.StringIO()
    try:
        # meshio prints why a reader failed and then calls sys.exit(1): keep what it said
        # for the one-line error instead of letting it end the process
        with contextlib.redirect_stdout(said), contextlib.redirect_stderr(said):
            raw = meshio.read(path)
    except (Exception, SystemExit) as exc:   # its ReadError, its exit, a parser's error
        text = str(exc) if isinstance(exc, Exception) else said.getvalue()
        lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
        why = lines[-1].removeprefix("Error: ") if lines else type(exc).__name__
        raise GeometryError(f"cannot read mesh '{path}': {why}") from None
    triangles = raw.cells_dict.get("triangle")
    if triangles is None:
        raise GeometryError(f"{path} holds no triangles")
    points = np.ascontiguousarray(raw.points[:, :2], float)
    store_npz(memo, {"points": points, "triangles": triangles})
    return points, triangles


def load_mesh(source: str | Path = "paper") -> TrimerMesh:
    """Load a preset (``coarse``, ``paper``, ``fine``) or a mesh file read by meshio.

    A file without a ``.json`` sidecar is taken to be of the default geometry.
    """
    if isinstance(source, str) and source in PRESETS:
        path, name = preset_path(source), source
    else:
        path = Path(source)
        name = path.stem
        if not path.exists():
            raise FileNotFoundError(
                f"mesh '{source}' is neither a preset ({', '.join(PRESETS)}) nor an existing file")
        if path.is_dir():
            raise GeometryError(f"mesh '{source}' is a directory, not a mesh file")
    points, triangles = _read_cells(path)
    sidecar = path.with_suffix(".json")
    geometry, spec = RingGeometry(), None
    if sidecar.exists():
        try:
            meta = json.loads(sidecar.read_text())
            geometry = RingGeometry(**meta["geometry"])
            spec = MeshSpec.from_dict(meta["spec"]) if meta.get("spec") else None
        except (ValueError, KeyError, TypeError, UnicodeDecodeError) as exc:
            raise GeometryError(f"mesh sidecar {sidecar} is not readable: {type(exc).__name__} "
                                f"{exc}") from None
    return from_arrays(points, triangles, geometry, spec, name)
