import numpy as np
import pytest

from meshes import GeometryError, MeshSpec, TrimerGeometry


def rot(deg):
    a = np.deg2rad(deg)
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def test_regions_are_congruent_and_tile_the_plate():
    g = TrimerGeometry()
    areas = [g.region_area_um2(j) for j in range(3)]
    assert np.allclose(areas, areas[0], rtol=1e-14)
    assert np.isclose(sum(areas), g.area_um2, rtol=1e-14)
    c = g.region_centroids
    # counter-clockwise numbering: region j+1 is region j turned by +120°
    for j in range(3):
        assert np.allclose(rot(120) @ c[j], c[(j + 1) % 3], atol=1e-12)
    assert np.allclose(c[0][0], 0.0) and c[0][1] > 0  # region 0 around the top vertex
    assert list(g.region_of(c)) == [0, 1, 2]


def test_hole_corners_point_at_edge_midpoints():
    g = TrimerGeometry()
    for h, m in zip(g.hole_vertices, g.edge_midpoints):
        assert np.isclose(h[0] * m[1] - h[1] * m[0], 0.0, atol=1e-12) and np.dot(h, m) > 0
    assert np.isclose(np.linalg.norm(g.outer_vertices[0] - g.outer_vertices[1]), 16.5)
    assert np.isclose(np.linalg.norm(g.hole_vertices[0] - g.hole_vertices[1]), 3.0)


@pytest.mark.parametrize("side, hole", [(16.5, 8.25), (16.5, 9.0), (-1.0, 3.0), (16.5, 0.0),
                                        (float("nan"), 3.0)])
def test_bad_geometry_is_refused(side, hole):
    with pytest.raises(GeometryError):
        TrimerGeometry(side, hole)


@pytest.mark.parametrize("kwargs", [dict(h_bulk_um=-1), dict(h_edge_um=2.0, h_bulk_um=1.0),
                                    dict(h_bulk_um=5.0), dict(h_edge_um=1e-5, edge_slope=0.01),
                                    dict(corner_slope=0.0)])
def test_bad_grading_is_refused(kwargs):
    with pytest.raises(GeometryError):
        MeshSpec(**kwargs)
