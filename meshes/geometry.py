"""Geometry of the trimer plate (paper: Appendix ``app:comsol``, Fig. ``fig:comsol``(a)).

An equilateral triangle of side ``side_um`` with its centroid at the origin and
one vertex straight up, a centred *inverted* triangular hole of side
``hole_side_um`` whose corners point at the midpoints of the outer edges, and
three straight cut segments from the hole corners to those midpoints.

Region numbering (it fixes the modulation phase 2πj/3 of eq:stressmod and so
which travelling direction is amplified): j = 0 is the region around the top
vertex, j = 1 the bottom-left, j = 2 the bottom-right, i.e. counter-clockwise.
Region j is centred on the polar angle 90° + 120°·j. With
σ_j ∝ cos(Γt + 2πj/3) the modulation peaks travel 0 → 2 → 1 (clockwise) and
the parametrically amplified travelling mode has centroid phases stepping by
−2π/3 from region j to j+1 (its peaks travel 0 → 1 → 2: counter-clockwise).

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
class TrimerGeometry:
    """The trimer plate: outer triangle, inverted hole, three radial cuts.

    Parameters
    ----------
    side_um
        Side of the outer equilateral triangle (µm).
    hole_side_um
        Side of the centred inverted triangular hole (µm).
    """

    side_um: float = 16.5
    hole_side_um: float = 3.0

    n_regions = 3
    """Three resonators: every count of regions in the code comes from here."""

    def __post_init__(self):
        if not (np.isfinite(self.side_um) and self.side_um > 0):
            raise GeometryError(f"side_um must be positive, got {self.side_um}")
        if not (np.isfinite(self.hole_side_um) and self.hole_side_um > 0):
            raise GeometryError(f"hole_side_um must be positive, got {self.hole_side_um}")
        # The hole corners lie on the rays to the outer edges' midpoints, so the
        # hole is strictly inside iff its circumradius is below the outer inradius.
        if self.hole_circumradius_um >= self.outer_inradius_um:
            raise GeometryError(
                f"hole (side {self.hole_side_um} µm) is not strictly inside the plate "
                f"(side {self.side_um} µm): need hole_side_um < side_um / 2 = {self.side_um / 2}")

    # --- derived lengths -------------------------------------------------
    @property
    def outer_circumradius_um(self) -> float:
        """Outer triangle circumradius (µm)."""
        return self.side_um / SQRT3

    @property
    def outer_inradius_um(self) -> float:
        """Outer triangle inradius (µm)."""
        return self.side_um / (2 * SQRT3)

    @property
    def hole_circumradius_um(self) -> float:
        """Hole circumradius (µm)."""
        return self.hole_side_um / SQRT3

    @property
    def hole_inradius_um(self) -> float:
        """Hole inradius (µm)."""
        return self.hole_side_um / (2 * SQRT3)

    # --- points ----------------------------------------------------------
    @property
    def outer_vertices(self) -> np.ndarray:
        """Outer triangle vertices at 90°, 210°, 330° (vertex j is in region j)."""
        return np.array([_polar(self.outer_circumradius_um, 90 + 120 * j)
                         for j in range(self.n_regions)])

    @property
    def hole_vertices(self) -> np.ndarray:
        """Hole corners at 30°, 150°, 270°, pointing at the outer edges' midpoints."""
        return np.array([_polar(self.hole_circumradius_um, 30 + 120 * j)
                         for j in range(self.n_regions)])

    @property
    def edge_midpoints(self) -> np.ndarray:
        """Midpoints of the outer edges, at 30°, 150°, 270°."""
        return np.array([_polar(self.outer_inradius_um, 30 + 120 * j)
                         for j in range(self.n_regions)])

    @property
    def cuts(self) -> np.ndarray:
        """The three cut segments, shape (3, 2, 2): hole corner → outer edge midpoint."""
        return np.stack([self.hole_vertices, self.edge_midpoints], axis=1)

    def region_polygon(self, j: int) -> np.ndarray:
        """Counter-clockwise pentagon of region j (hole corners, cut ends, outer vertex)."""
        h, m, v = self.hole_vertices, self.edge_midpoints, self.outer_vertices
        # region 0 lies between the rays at 30° (index 0) and 150° (index 1)
        a, b = j % self.n_regions, (j + 1) % self.n_regions
        return np.array([h[a], m[a], v[j], m[b], h[b]])

    def region_area_um2(self, j: int) -> float:
        """Area of region j (µm²)."""
        return polygon_area_centroid(self.region_polygon(j))[0]

    @property
    def region_centroids(self) -> np.ndarray:
        """Area centroids of the three region polygons (the probe points), shape (3, 2)."""
        return np.array([polygon_area_centroid(self.region_polygon(j))[1]
                         for j in range(self.n_regions)])

    @property
    def area_um2(self) -> float:
        """Plate area without the hole (µm²)."""
        return SQRT3 / 4 * (self.side_um ** 2 - self.hole_side_um ** 2)

    def region_of(self, xy: np.ndarray) -> np.ndarray:
        """Region index 0, 1, 2 of points (shape (2, n) or (n, 2)) from their polar angle."""
        xy = np.asarray(xy)
        x, y = (xy[0], xy[1]) if xy.shape[0] == 2 and xy.ndim == 2 else (xy[..., 0], xy[..., 1])
        angle = np.rad2deg(np.arctan2(y, x))
        return (np.floor(((angle - 30.0) % 360.0) / 120.0)).astype(int)

    def to_dict(self) -> dict:
        """Side and hole side (the sidecar's ``geometry``)."""
        return asdict(self)
