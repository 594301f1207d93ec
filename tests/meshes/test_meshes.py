import numpy as np
import pytest
from scipy.spatial import cKDTree

from meshes import PRESETS, generate_mesh, load_mesh, save_mesh


def _point_set_invariant(p, matrix):
    q = matrix @ p
    d, _ = cKDTree(p.T).query(q.T)
    return d.max()


def test_coarse_preset_has_tags_and_symmetry(coarse_mesh):
    tm = coarse_mesh
    assert 200 <= tm.n_triangles <= 1000
    counts = np.bincount(tm.region, minlength=3)
    assert counts[0] == counts[1] == counts[2]
    b = tm.mesh.boundaries
    assert len(b["outer"]) and len(b["inner"]) and len(b["interface"])
    # the interface facets lie on the three cuts
    mid = tm.mesh.p[:, tm.mesh.facets[:, b["interface"]]].mean(axis=1)
    angle = np.rad2deg(np.arctan2(mid[1], mid[0])) % 360
    assert np.all(np.min(np.abs(angle[:, None] - [30, 150, 270]), axis=1) < 1e-6)
    a = np.deg2rad(120)
    r120 = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    mirror = np.diag([-1.0, 1.0])
    assert _point_set_invariant(tm.mesh.p, r120) < 1e-9
    assert _point_set_invariant(tm.mesh.p, mirror) < 1e-9


def test_region_tags_come_from_geometry(coarse_mesh):
    tm = coarse_mesh
    centers = tm.mesh.p[:, tm.mesh.t].mean(axis=1)
    assert np.array_equal(tm.region, tm.geometry.region_of(centers))


def test_committed_presets_match_generator():
    import json

    import gmsh

    from meshes import preset_path

    fresh = generate_mesh("coarse")
    stored = load_mesh("coarse")
    made_with = json.loads(preset_path("coarse").with_suffix(".json").read_text())["gmsh_version"]
    if made_with == gmsh.__version__:  # same mesher: the same mesh, node for node
        assert fresh.n_triangles == stored.n_triangles
        order = lambda p: p[:, np.lexsort(p)]  # noqa: E731
        assert np.allclose(order(fresh.mesh.p), order(stored.mesh.p), atol=1e-9)
    else:  # another gmsh release may place nodes differently, never grade differently
        assert abs(fresh.n_triangles - stored.n_triangles) < 0.1 * stored.n_triangles


@pytest.mark.parametrize("name, lo, hi", [("paper", 2000, 3200), ("fine", 5000, 30000)])
def test_preset_sizes(name, lo, hi):
    assert lo <= load_mesh(name).n_triangles <= hi


def test_save_load_roundtrip_custom_geometry(tmp_path):
    spec = PRESETS["coarse"].__class__(
        geometry=PRESETS["coarse"].geometry.__class__(10.0, 2.0), h_bulk_um=0.8, h_edge_um=0.3,
        edge_slope=0.8, h_corner_um=0.05, corner_slope=0.8)
    tm = generate_mesh(spec)
    path = save_mesh(tm, tmp_path / "custom.vtu")
    back = load_mesh(path)
    assert back.geometry.side_um == 10.0 and back.geometry.hole_side_um == 2.0
    assert back.n_triangles == tm.n_triangles
    assert np.array_equal(back.region, tm.region)
    import meshio
    raw = meshio.read(path)
    assert set(raw.cell_data) >= {"region", "boundary"}


def test_missing_mesh_file_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="neither a preset"):
        load_mesh(tmp_path / "nope.vtu")


def test_a_mesh_read_before_is_read_without_meshio_and_a_changed_file_afresh(tmp_path,
                                                                              monkeypatch):
    """The parsed cells are memoised per file content: the second read of a file needs no
    meshio (its import is most of a warm modal command's mesh time); a file rewritten with
    other content is parsed again, not served from the memo."""
    import sys

    monkeypatch.setenv("CHIRAL_PLATES_CACHE", str(tmp_path / "cache"))
    tm = load_mesh("coarse")                        # parsed by meshio, memoised
    path = save_mesh(generate_mesh("coarse"), tmp_path / "m.vtu")
    load_mesh(path)
    with monkeypatch.context() as m:
        m.setitem(sys.modules, "meshio", None)      # any import of meshio now fails
        again, mine = load_mesh("coarse"), load_mesh(path)
    assert again.key == tm.key and np.array_equal(again.region, tm.region)
    assert mine.n_triangles == tm.n_triangles
    save_mesh(load_mesh("paper"), path)             # the same name, other content
    assert load_mesh(path).n_triangles == load_mesh("paper").n_triangles != tm.n_triangles
