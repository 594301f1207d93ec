"""Graded, exactly C_Nv-symmetric meshes of a ring plate (C3v: the trimer), generated
with gmsh.

gmsh meshes one half of region 0 (the part with x ≥ 0); the half is mirrored
about the y axis and the resulting region rotated by 360°·j/N. The mesh is thus
invariant under the plate's symmetry group, so every doublet of modes is
degenerate up to round-off and the chiral basis is clean. Nodes on the mirror
line and on the cuts coincide between copies by construction and are merged.

Size control: the clamped-edge bending boundary layer is √(D/N0) ≈ 0.035 µm
wide, so the element size grows linearly from ``h_edge_um`` at the clamped
edges, by ``edge_slope`` µm per µm of distance, up to ``h_bulk_um``. The hole's
re-entrant (300°) corners, where the membrane solution behaves like r^0.6, limit
the accuracy most: there the size grows from ``h_corner_um`` by
``corner_slope`` per µm (a linear, i.e. geometric-layer, grading, which is close
to optimal for quintic elements at an r^0.6 singularity).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from .geometry import GeometryError, RingGeometry


@dataclass(frozen=True)
class MeshSpec:
    """Everything that defines a mesh: geometry plus grading (lengths in µm)."""

    geometry: RingGeometry = field(default_factory=RingGeometry)
    h_bulk_um: float = 0.6
    h_edge_um: float = 0.12
    edge_slope: float = 0.5
    h_corner_um: float = 0.01
    corner_slope: float = 0.3
    max_triangles: int = 400_000

    def __post_init__(self):
        for name in ("h_bulk_um", "h_edge_um", "edge_slope", "h_corner_um", "corner_slope"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise GeometryError(f"{name} must be positive, got {value}")
        if self.h_edge_um > self.h_bulk_um or self.h_corner_um > self.h_bulk_um:
            raise GeometryError("h_edge_um and h_corner_um must not exceed h_bulk_um")
        region_width = self.geometry.outer_inradius_um - self.geometry.hole_circumradius_um
        if self.h_bulk_um > region_width / 2:
            raise GeometryError(
                f"h_bulk_um = {self.h_bulk_um} cannot resolve the regions: the cut is only "
                f"{region_width:.3g} µm long (need h_bulk_um <= {region_width / 2:.3g})")
        if self.estimated_triangles() > self.max_triangles:
            raise GeometryError(
                f"grading cannot be met within max_triangles = {self.max_triangles}: "
                f"about {self.estimated_triangles():.3g} triangles would be needed")

    def estimated_triangles(self) -> float:
        """Rough triangle count (area / mean element area), for refusing absurd gradings."""
        g = self.geometry
        perimeter = g.n_regions * (g.side_um + g.hole_side_um)   # outer + inner edges
        # linear growth h(d) = h_e + s d over the grading band: ∫ dd / h(d)² per unit length
        band = (1 / self.h_edge_um - 1 / self.h_bulk_um) / self.edge_slope
        corner = (g.n_regions * 2 * np.pi * np.log(self.h_bulk_um / self.h_corner_um)
                  / self.corner_slope ** 2)
        n = 2.3 * (g.area_um2 / self.h_bulk_um ** 2 + perimeter / 2 * band + corner)
        return float(n)

    def to_dict(self) -> dict:
        """Geometry and grading (the sidecar's ``spec``)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "MeshSpec":
        """From :meth:`to_dict`'s output."""
        d = dict(d)
        d["geometry"] = RingGeometry(**d.get("geometry", {}))
        return cls(**d)


PRESETS: dict[str, MeshSpec] = {
    # a few hundred triangles: for tests
    "coarse": MeshSpec(h_bulk_um=1.5, h_edge_um=0.4, edge_slope=0.8,
                       h_corner_um=0.05, corner_slope=0.8),
    # about 2,500 triangles, like the reference model
    "paper": MeshSpec(h_bulk_um=0.8, h_edge_um=0.15, edge_slope=0.5,
                      h_corner_um=0.004, corner_slope=0.6),
    # graded so that ω0 is converged to 1e-4 relative (docs/convergence.md)
    "fine": MeshSpec(h_bulk_um=0.5, h_edge_um=0.08, edge_slope=0.4,
                     h_corner_um=0.001, corner_slope=0.25),
}


def _half_region_gmsh(spec: MeshSpec) -> tuple[np.ndarray, np.ndarray]:
    """Mesh the x ≥ 0 half of region 0 with gmsh; return points (n, 2), triangles (m, 3)."""
    import gmsh

    g = spec.geometry
    p0 = np.array([0.0, g.hole_inradius_um])
    h30 = g.hole_vertices[0]
    m30 = g.edge_midpoints[0]
    v90 = g.outer_vertices[0]
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("ring-half-region")
        geo = gmsh.model.geo
        tags = [geo.addPoint(x, y, 0.0) for x, y in (p0, h30, m30, v90)]
        inner = geo.addLine(tags[0], tags[1])
        cut = geo.addLine(tags[1], tags[2])
        outer = geo.addLine(tags[2], tags[3])
        mirror = geo.addLine(tags[3], tags[0])
        loop = geo.addCurveLoop([inner, cut, outer, mirror])
        geo.addPlaneSurface([loop])
        geo.synchronize()

        fld = gmsh.model.mesh.field
        dist_edges = fld.add("Distance")
        fld.setNumbers(dist_edges, "CurvesList", [inner, outer])
        fld.setNumber(dist_edges, "Sampling", 400)
        th_edges = fld.add("Threshold")
        fld.setNumber(th_edges, "InField", dist_edges)
        fld.setNumber(th_edges, "SizeMin", spec.h_edge_um)
        fld.setNumber(th_edges, "SizeMax", spec.h_bulk_um)
        fld.setNumber(th_edges, "DistMin", 0.0)
        fld.setNumber(th_edges, "DistMax", (spec.h_bulk_um - spec.h_edge_um) / spec.edge_slope)
        dist_corner = fld.add("Distance")
        fld.setNumbers(dist_corner, "PointsList", [tags[1]])
        th_corner = fld.add("Threshold")
        fld.setNumber(th_corner, "InField", dist_corner)
        fld.setNumber(th_corner, "SizeMin", spec.h_corner_um)
        fld.setNumber(th_corner, "SizeMax", spec.h_bulk_um)
        fld.setNumber(th_corner, "DistMin", 0.0)
        fld.setNumber(th_corner, "DistMax",
                      (spec.h_bulk_um - spec.h_corner_um) / spec.corner_slope)
        fmin = fld.add("Min")
        fld.setNumbers(fmin, "FieldsList", [th_edges, th_corner])
        fld.setAsBackgroundMesh(fmin)
        for opt, val in (("Mesh.MeshSizeExtendFromBoundary", 0), ("Mesh.MeshSizeFromPoints", 0),
                         ("Mesh.MeshSizeFromCurvature", 0), ("Mesh.Algorithm", 6),
                         ("Mesh.RandomFactor", 1e-9)):
            gmsh.option.setNumber(opt, val)
        gmsh.model.mesh.generate(2)

        node_tags, coords, _ = gmsh.model.mesh.getNodes()
        xy = coords.reshape(-1, 3)[:, :2]
        index = {int(t): i for i, t in enumerate(node_tags)}
        etypes, _, enodes = gmsh.model.mesh.getElements(dim=2)
        tri = np.concatenate([en for et, en in zip(etypes, enodes) if et == 2]).reshape(-1, 3)
        tri = np.vectorize(index.__getitem__)(tri.astype(int))
    finally:
        gmsh.finalize()
    # snap nodes gmsh put on the mirror line exactly onto it
    xy[np.abs(xy[:, 0]) < 1e-12 * g.side_um, 0] = 0.0
    return xy, tri


def _rotation(deg: float) -> np.ndarray:
    a = np.deg2rad(deg)
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def symmetric_mesh_arrays(spec: MeshSpec) -> tuple[np.ndarray, np.ndarray]:
    """Full C_Nv-symmetric mesh: points (n, 2) and triangles (m, 3), duplicates merged."""
    xy, tri = _half_region_gmsh(spec)
    mirror = xy * np.array([-1.0, 1.0])
    region0 = [(xy, tri), (mirror, tri[:, ::-1])]
    pts, tris, offset = [], [], 0
    n = spec.geometry.n_regions
    for deg in (360.0 * j / n for j in range(n)):
        rot = _rotation(deg)
        for p, t in region0:
            pts.append(p @ rot.T)
            tris.append(t + offset)
            offset += len(p)
    pts = np.concatenate(pts)
    tris = np.concatenate(tris)
    # merge coincident nodes (mirror line and cuts): each cluster is tight and
    # far smaller than an element, so its lowest index represents it
    tol = 1e-9 * spec.geometry.side_um
    neighbours = cKDTree(pts).query_ball_point(pts, tol)
    representative = np.array([min(n) for n in neighbours])
    keep, new_index = np.unique(representative, return_inverse=True)
    return pts[keep], new_index[tris]
