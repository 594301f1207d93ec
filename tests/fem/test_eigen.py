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


def test_operators_are_cached(coarse_mesh):
    first = plate_operators(coarse_mesh)
    second = plate_operators(coarse_mesh)
    assert second.from_cache
    for k in first.matrices:
        assert (first.matrices[k] != second.matrices[k]).nnz == 0
    if not first.from_cache:
        assert second.assembly_s < 0.2 * first.assembly_s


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
