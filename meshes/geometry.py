"""Geometry of a ring of N plate resonators; N = 3 is the paper's trimer (Appendix
``app:comsol``, Fig. ``fig:comsol``(a)).

A regular N-gon of side ``side_um`` with its centre at the origin and one vertex
straight up, a centred *inverted* N-gon hole of side ``hole_side_um`` whose corners
point at the midpoints of the outer edges, and N straight cut segments from the hole
corners to those midpoints, bounding the N regions (resonators).

Region numbering (it fixes the modulation phase 2πj/N of eq:stressmod and so which
travelling direction is amplified): j = 0 is the region around the top vertex, then
counter-clockwise; region j is centred on the polar angle 90° + 360°·j/N (for the
trimer: j = 1 bottom-left, j = 2 bottom-right). With σ_j ∝ cos(Γt + 2πj/N) the
parametrically amplified travelling mode is the doublet m = (N − 1)/2 whose centroid
phases step by −2πm/N from region j to j+1 (for the trimer −2π/3: its peaks travel
0 → 1 → 2, counter-clockwise).

All lengths are in µm.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

SQRT3 = np.sqrt(3.0)


class GeometryError(ValueError):
    """Raised for a plate geometry that cannot be built."""


def _polar(radius: float, angle_deg: float) -> np.ndarray:
    a = np.deg2rad(angle_deg)
    return np.array([radius * np.cos(a), radius * np.sin(a)])


def _cos_half_sector(n: int) -> float:
    """cos(π/N); 1/2 exactly for the trimer (np.cos(π/3) is 1/2 + 1 ulp), so its
    lengths stay those of the closed forms s/√3, s/(2√3) to the last bit."""
    return 0.5 if n == 3 else float(np.cos(np.pi / n))


def polygon_area_centroid(points: np.ndarray) -> tuple[float, np.ndarray]:
    """Signed area and area centroid of a simple polygon (shoelace formula)."""
    x, y = points[:, 0], points[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = 0.5 * cross.sum()
    cx = ((x + xn) * cross).sum() / (6.0 * area)
    cy = ((y + yn) * cross).sum() / (6.0 * area)
    return float(area), np.array([cx, cy])


@dataclass(frozen=True)
class RingGeometry:
    """A ring plate of N resonators: outer N-gon, inverted N-gon hole, N radial cuts.

    Parameters
    ----------
    side_um
        Side of the outer regular N-gon (µm).
    hole_side_um
        Side of the centred inverted N-gon hole (µm).
    resonators
        N, the number of regions (at least 3).
    """

    side_um: float = 16.5
    hole_side_um: float = 3.0
    resonators: int = 3

    def __post_init__(self):
        if isinstance(self.resonators, bool) or not isinstance(self.resonators, (int, np.integer)) \
                or self.resonators < 3:
            raise GeometryError(f"resonators must be an integer N >= 3, got {self.resonators!r}")
        if not (np.isfinite(self.side_um) and self.side_um > 0):
            raise GeometryError(f"side_um must be positive, got {self.side_um}")
        if not (np.isfinite(self.hole_side_um) and self.hole_side_um > 0):
            raise GeometryError(f"hole_side_um must be positive, got {self.hole_side_um}")
        # The hole corners lie on the rays to the outer edges' midpoints, so the
        # hole is strictly inside iff its circumradius is below the outer inradius.
        if self.hole_circumradius_um >= self.outer_inradius_um:
            limit = self.side_um * _cos_half_sector(self.resonators)
            raise GeometryError(
                f"hole (side {self.hole_side_um} µm) is not strictly inside the plate "
                f"(side {self.side_um} µm): need hole_side_um < side_um·cos(π/N) = {limit:.6g}")

    @property
    def n_regions(self) -> int:
        """N: every count of regions in the code comes from here."""
        return int(self.resonators)

    @property
    def _sector_deg(self) -> float:
        return 360.0 / self.n_regions

    # --- derived lengths -------------------------------------------------
    @property
    def outer_circumradius_um(self) -> float:
        """Outer N-gon circumradius s/(2 sin(π/N)) (µm)."""
        return self.side_um / (2 * np.sin(np.pi / self.n_regions))

    @property
    def outer_inradius_um(self) -> float:
        """Outer N-gon inradius (µm)."""
        return self.outer_circumradius_um * _cos_half_sector(self.n_regions)

    @property
    def hole_circumradius_um(self) -> float:
        """Hole circumradius (µm)."""
        return self.hole_side_um / (2 * np.sin(np.pi / self.n_regions))

    @property
    def hole_inradius_um(self) -> float:
        """Hole inradius (µm)."""
        return self.hole_circumradius_um * _cos_half_sector(self.n_regions)

    # --- points ----------------------------------------------------------
    @property
    def outer_vertices(self) -> np.ndarray:
        """Outer vertices at 90° + 360°·j/N (vertex j is in region j)."""
        return np.array([_polar(self.outer_circumradius_um, 90 + self._sector_deg * j)
                         for j in range(self.n_regions)])

    @property
    def cut_angles_deg(self) -> np.ndarray:
        """Polar angles of the cuts, 90° − 180°/N + 360°·j/N (30°, 150°, 270° for N = 3)."""
        return np.array([90 - self._sector_deg / 2 + self._sector_deg * j
                         for j in range(self.n_regions)])

    @property
    def hole_vertices(self) -> np.ndarray:
        """Hole corners on the cut angles, pointing at the outer edges' midpoints."""
        return np.array([_polar(self.hole_circumradius_um, a) for a in self.cut_angles_deg])

    @property
    def edge_midpoints(self) -> np.ndarray:
        """Midpoints of the outer edges, on the cut angles."""
        return np.array([_polar(self.outer_inradius_um, a) for a in self.cut_angles_deg])

    @property
    def edge_normal_angles_deg(self) -> np.ndarray:
        """Polar angles of the outer edges' outward normals (the cut angles)."""
        return self.cut_angles_deg

    @property
    def cuts(self) -> np.ndarray:
        """The N cut segments, shape (N, 2, 2): hole corner → outer edge midpoint."""
        return np.stack([self.hole_vertices, self.edge_midpoints], axis=1)

    def region_polygon(self, j: int) -> np.ndarray:
        """Counter-clockwise pentagon of region j (hole corners, cut ends, outer vertex)."""
        h, m, v = self.hole_vertices, self.edge_midpoints, self.outer_vertices
        # region 0 lies between the first two cut angles
        a, b = j % self.n_regions, (j + 1) % self.n_regions
        return np.array([h[a], m[a], v[j], m[b], h[b]])

    def region_area_um2(self, j: int) -> float:
        """Area of region j (µm²)."""
        return polygon_area_centroid(self.region_polygon(j))[0]

    @property
    def region_centroids(self) -> np.ndarray:
        """Area centroids of the N region polygons (the probe points), shape (N, 2)."""
        return np.array([polygon_area_centroid(self.region_polygon(j))[1]
                         for j in range(self.n_regions)])

    @property
    def area_um2(self) -> float:
        """Plate area without the hole (µm²): N/4·cot(π/N)·(s² − h²)."""
        n = self.n_regions
        return n / (4 * np.tan(np.pi / n)) * (self.side_um ** 2 - self.hole_side_um ** 2)

    def region_of(self, xy: np.ndarray) -> np.ndarray:
        """Region index 0 … N−1 of points (shape (2, n) or (n, 2)) from their polar angle."""
        xy = np.asarray(xy)
        x, y = (xy[0], xy[1]) if xy.shape[0] == 2 and xy.ndim == 2 else (xy[..., 0], xy[..., 1])
        angle = np.rad2deg(np.arctan2(y, x))
        first = self.cut_angles_deg[0]
        return (np.floor(((angle - first) % 360.0) / self._sector_deg)).astype(int) % self.n_regions

    def to_dict(self) -> dict:
        """Side, hole side and N (the sidecar's ``geometry``)."""
        return asdict(self)


TrimerGeometry = RingGeometry
"""The paper's trimer is the ring of N = 3 (the default)."""
