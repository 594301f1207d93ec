"""Rings of N plate resonators (meshes/geometry.py, meshes/generate.py): N = 3 is the
trimer to the last bit, any N meshes exactly C_Nv, and a geometry that cannot be built is
refused in one line."""
import dataclasses

import numpy as np
import pytest
from scipy.spatial import cKDTree

from meshes import PRESETS, GeometryError, RingGeometry, generate_mesh, load_mesh

SQRT3 = np.sqrt(3.0)


def test_the_ring_of_three_is_the_trimer_to_the_last_bit():
    g = RingGeometry(16.5, 3.0)
    assert g.n_regions == 3
    assert g.outer_circumradius_um == 16.5 / SQRT3 and g.outer_inradius_um == 16.5 / (2 * SQRT3)
    assert g.hole_circumradius_um == 3.0 / SQRT3 and g.hole_inradius_um == 3.0 / (2 * SQRT3)
    assert list(g.cut_angles_deg) == [30.0, 150.0, 270.0]
    for name in ("coarse", "paper"):       # the committed presets regenerate identically
        made, kept = generate_mesh(name), load_mesh(name)
        assert np.array_equal(made.mesh.p, kept.mesh.p) and np.array_equal(made.mesh.t, kept.mesh.t)


@pytest.mark.parametrize("n, side, hole", [(5, 11.0, 4.0), (4, 12.0, 3.0), (7, 9.0, 3.0)])
def test_a_ring_mesh_is_exactly_cnv_symmetric(n, side, hole):
    g = RingGeometry(side, hole, n)
    tm = generate_mesh(dataclasses.replace(PRESETS["coarse"], geometry=g))
    p = tm.mesh.p
    tree = cKDTree(p.T)
    a = 2 * np.pi / n
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    for image in (rot @ p, p * np.array([[-1.0], [1.0]])):     # rotation, mirror
        assert tree.query(image.T)[0].max() < 1e-12 * side
    assert np.all(np.bincount(tm.region) == tm.n_triangles // n)
    assert tm.n_regions == n and len(tm.geometry.region_centroids) == n
    # every boundary facet is clamped, on the outer N-gon or on the hole
    assert len(tm.mesh.boundaries["outer"]) + len(tm.mesh.boundaries["inner"]) == \
        len(tm.mesh.boundary_facets())
    assert np.isclose(sum(g.region_area_um2(j) for j in range(n)), g.area_um2, rtol=1e-13)


@pytest.mark.parametrize("kwargs, message", [
    ({"resonators": 2}, "N >= 3"), ({"resonators": 4.5}, "integer"),
    ({"side_um": 11.0, "hole_side_um": 9.0, "resonators": 5}, "not strictly inside")])
def test_a_ring_that_cannot_be_built_is_refused(kwargs, message):
    with pytest.raises(GeometryError, match=message):
        RingGeometry(**kwargs)
