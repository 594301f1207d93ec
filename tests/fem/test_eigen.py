import numpy as np
import pytest

from fem import plate_operators


def test_spectrum_structure(coarse_modes):
    w = coarse_modes.omega_rad_per_us
    assert np.all(np.diff(w) >= 0)
    assert 51.5 < w[0] < 53.0 and 54.0 < w[1] < 55.5           # ω0 ≈ 52.1, ω1 ≈ 54.7 rad/µs
    assert coarse_modes.degenerate_split < 1e-10               # exact C3v mesh
    assert (w[3] - w[2]) / w[2] > 0.2                          # the next mode is well separated
    assert np.allclose(coarse_modes.f_MHz, w / (2 * np.pi))


def test_modes_are_mass_orthonormal(coarse_modes):
    r = coarse_modes
    gram = r.modes.T @ r.operators.mass_matrix(r.material) @ r.modes
    assert np.allclose(gram, np.eye(gram.shape[0]), atol=1e-8)


def test_canonical_pair_rotation_and_symmetry(coarse_modes):
    r = coarse_modes
    c0 = r.centroid_values(r.modes[:, 0])
    assert np.allclose(c0, c0[0], rtol=1e-8) and c0[0] > 0     # in-phase mode
    c1 = r.centroid_values(r.modes[:, 1])
    c2 = r.centroid_values(r.modes[:, 2])
    assert np.isclose(c1[1], c1[2], rtol=1e-8) and c1[0] > 0   # symmetric about region 0's axis
    assert abs(c2[0]) < 1e-8 * abs(c2).max() and c2[1] > 0     # antisymmetric
    # the symmetric member is mirror-symmetric as a field, not only at the centroids
    p = r.operators.trimesh.mesh.p
    from scipy.spatial import cKDTree
    _, mirror = cKDTree(p.T).query(np.vstack([-p[0], p[1]]).T)
    v1 = r.vertex_values(r.modes[:, 1])
    v2 = r.vertex_values(r.modes[:, 2])
    assert np.allclose(v1[mirror], v1, atol=1e-8 * abs(v1).max())
    assert np.allclose(v2[mirror], -v2, atol=1e-8 * abs(v2).max())


@pytest.mark.parametrize("which, step", [("ccw", -2 * np.pi / 3), ("cw", 2 * np.pi / 3)])
def test_chiral_basis_phase_steps(coarse_modes, which, step):
    r = coarse_modes
    assert np.allclose(r.chiral_phase_steps(which), step, atol=1e-8)
    c = r.centroid_values(r.chiral_modes[which])
    assert np.allclose(np.abs(c), np.abs(c[0]), rtol=1e-8)
    psi = r.chiral_modes[which]
    assert np.isclose(np.vdot(psi, r.operators.mass_matrix(r.material) @ psi).real, 1.0)


@pytest.mark.slow
def test_operators_are_cached_and_keyed_by_the_mesh(coarse_mesh, tmp_path, monkeypatch):
    monkeypatch.setenv("CHIRAL_PLATES_CACHE", str(tmp_path))      # a cold cache of its own
    first = plate_operators(coarse_mesh)
    second = plate_operators(coarse_mesh)
    assert not first.from_cache and second.from_cache
    for k in first.matrices:
        assert (first.matrices[k] != second.matrices[k]).nnz == 0
    assert second.assembly_s < 0.2 * first.assembly_s
    # another mesh (one node moved) never hits this entry
    from meshes.io import from_arrays
    m = coarse_mesh.mesh
    p = m.p.copy()
    interior = np.setdiff1d(np.arange(p.shape[1]), m.facets[:, m.boundary_facets()].ravel())
    p[:, interior[0]] += 1e-3
    moved = from_arrays(p.T, m.t.T, coarse_mesh.geometry)
    assert moved.key != coarse_mesh.key
    assert not plate_operators(moved).from_cache


def test_prestress_raises_frequencies(coarse_mesh, coarse_modes):
    from fem import Prestress, eigen_study

    stiffer = eigen_study(coarse_mesh, n=3, prestress=Prestress(sigma0_pa=2e7))
    ratio = stiffer.omega_rad_per_us[0] / coarse_modes.omega_rad_per_us[0]
    assert 1.38 < ratio < np.sqrt(2)   # tension-dominated: close to √2, bending keeps it below


def test_export_vtu_xdmf_png(coarse_modes, tmp_path):
    import meshio

    from fem.export import plot_modes, write_modes

    for suffix in (".vtu", ".xdmf"):
        path = write_modes(coarse_modes, tmp_path / f"modes{suffix}")
        back = meshio.read(path)
        assert {"mode_0", "mode_1", "ccw_phase_rad", "ccw_amplitude"} <= set(back.point_data)
        assert np.isclose(np.abs(back.point_data["mode_1"]).max(), 1.0)
    png = plot_modes(coarse_modes, tmp_path / "modes.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ValueError, match="vtu or .xdmf"):
        write_modes(coarse_modes, tmp_path / "modes.txt")


def test_canonical_rotation_does_not_depend_on_the_solver_s_rotation(coarse_modes):
    """Whatever rotation of the degenerate pair the eigensolver returns, the study's
    canonical pair and chiral modes are the same (up to sign and global phase)."""
    from fem.eigen import canonical_pair
    r = coarse_modes
    pair = r.modes[:, 1:3]
    probe = r.operators.centroid_probe
    for angle in (0.3, 1.9, -2.4):
        rot = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
        again, chiral = canonical_pair(pair @ rot, probe)
        for k in range(2):
            assert min(np.abs(again[:, k] - pair[:, k]).max(),
                       np.abs(again[:, k] + pair[:, k]).max()) < 1e-9 * np.abs(pair).max()
        c = probe @ chiral["ccw"]
        assert np.allclose(np.angle(np.roll(c, -1) / c), -2 * np.pi / 3, atol=1e-9)


def test_eigen_study_on_a_slightly_asymmetric_mesh(coarse_mesh):
    """Nodes moved at random by 1e-4 of the element size split the pair by ~1e-5 and
    rotate it arbitrarily; the canonical pair and the chiral phase steps survive."""
    from fem import eigen_study
    from meshes.io import from_arrays
    m = coarse_mesh.mesh
    p = m.p.copy()
    interior = np.setdiff1d(np.arange(p.shape[1]), m.facets[:, m.boundary_facets()].ravel())
    p[:, interior] += 2e-5 * np.random.default_rng(3).standard_normal((2, len(interior)))
    r = eigen_study(from_arrays(p.T, m.t.T, coarse_mesh.geometry), n=4)
    assert 1e-9 < r.degenerate_split < 1e-4
    assert np.allclose(r.chiral_phase_steps("ccw"), -2 * np.pi / 3, atol=2e-2)
    c1 = r.centroid_values(r.modes[:, 1])
    assert abs(c1[1] - c1[2]) < 2e-2 * abs(c1).max() and c1[0] > 0      # symmetric member


@pytest.mark.slow
def test_a_corrupted_cache_entry_is_discarded_and_rebuilt(coarse_mesh, tmp_path, monkeypatch,
                                                          capsys):
    monkeypatch.setenv("CHIRAL_PLATES_CACHE", str(tmp_path))
    good = plate_operators(coarse_mesh)
    (entry,) = tmp_path.glob("operators-*.npz")
    entry.write_bytes(entry.read_bytes()[: entry.stat().st_size // 3])      # truncated
    again = plate_operators(coarse_mesh)
    assert not again.from_cache and "discarded unreadable cache entry" in capsys.readouterr().err
    assert (again.matrices["mass"] != good.matrices["mass"]).nnz == 0
    assert plate_operators(coarse_mesh).from_cache                      # stored afresh


@pytest.mark.slow
def test_the_modal_basis_cache_is_keyed_by_the_physics(coarse_mesh, tmp_path, monkeypatch):
    """A cached modal basis is never reused for another prestress (or material)."""
    from fem.config import SimulationConfig
    from fem.modal_operators import modal_operators
    from fem.simulation import Simulation
    monkeypatch.setenv("CHIRAL_PLATES_CACHE", str(tmp_path))
    base = SimulationConfig(mesh="coarse", prewarp_modes=0)
    a = modal_operators(Simulation(base), 4).quartic
    a2 = modal_operators(Simulation(base.replace(sigma0_pa=2e7)), 4).quartic
    assert len(list(tmp_path.glob("modalops-*.npz"))) == 2
    assert not np.allclose(a, a2)
