"""Harmonic balance of the full plate (coarse): the residual against the plate's own
time-domain force, the exact Jacobian, and the steady state against the modal orbit."""
import numpy as np
import pytest

from fem.harmonic_balance import HarmonicBalance, HarmonicBasis, solve_harmonic_balance
from fem.modal import modal_model
from fem.plate_floquet import floquet_multipliers
from fem.steady import lifted_start
from reduction.starts import apriori_chiral_orbit

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def model():
    return modal_model("coarse", 0.1)


@pytest.fixture(scope="module")
def start(model):
    return apriori_chiral_orbit(model)


def _random_orbit(model, problem, seed=0, size_um=3e-3):
    """Random coefficients on the lowest 12 modes, scaled so that the largest centroid
    coefficient is ``size_um``: a smooth field of the plate's size."""
    rng = np.random.default_rng(seed)
    c = model.phi[:, :12] @ rng.standard_normal((12, problem.basis.size))
    c *= size_um / np.abs(problem.plate.probe @ c).max()
    return c.ravel(order="F")


def test_basis_refuses_even_harmonics_and_aliasing_samples():
    with pytest.raises(ValueError, match="odd"):
        HarmonicBasis(1.0, (1, 2))
    with pytest.raises(ValueError, match="alias"):
        HarmonicBasis(1.0, (1, 3), samples=6)
    assert HarmonicBasis(1.0, (3, 1)).harmonics == (1, 3)


def test_the_residual_is_the_galerkin_projection_of_the_plates_own_force(model):
    """R(x) against (2/T)∫φ_i [Mÿ + Cẏ + f(y, t)] dt on a fine time grid, with f the plate's
    force (bending, modulated prestress, condensed stretching) of each sampled state: the
    AFT projection with its few half-period samples is exact for the kept harmonics."""
    hb = HarmonicBalance.of_modal(model, (1, 3, 5))
    plate = hb.plate
    x = _random_orbit(model, hb)
    b = hb.basis
    n = 64
    t = np.arange(n) * (b.period / n)
    c = hb.coefficients(x)
    y, v, a = (c @ b.values(t, k).T for k in range(3))
    r = np.column_stack([plate.mass @ a[:, k] + plate.damping @ v[:, k] + plate.force(y[:, k], t[k])
                         for k in range(n)])
    expected = ((2.0 / n) * r @ b.values(t)).ravel(order="F")
    got = hb.residual(x)
    assert np.linalg.norm(got - expected) < 1e-9 * np.linalg.norm(expected)
    # the stretching matters at this size (the test is not linear algebra only)
    lin = hb.linear_times(x)
    assert np.linalg.norm(got - lin) > 1e-3 * np.linalg.norm(expected)


def test_the_preconditioners_blocks_are_the_linear_part_and_the_geometric_stiffness(model):
    """Assembled from its blocks with every coupling kept, the preconditioner at x = 0 is
    J_lin, the operator the residual applies without assembling it (Σ_m A_m X S_mᵀ); at
    an orbit it adds a symmetric geometric stiffness. The default keeps no block between
    harmonics (each harmonic's cosine and sine together)."""
    hb = HarmonicBalance.of_modal(model, (1, 3, 5))
    v = _random_orbit(model, hb, 3)
    full = hb.preconditioner_matrix(np.zeros(hb.size), reach=None)
    assert np.linalg.norm(full @ v - hb.linear_times(v)) < 1e-12 * np.linalg.norm(hb.linear_times(v))
    x = _random_orbit(model, hb, 1)
    geo = hb.preconditioner_matrix(x, reach=None) - full
    assert abs(geo - geo.T).max() < 1e-12 * abs(geo).max() and abs(geo).max() > 0
    own = hb.preconditioner_matrix(x).tocoo()
    harmonic = lambda i: (i // hb.n) // 2  # noqa: E731 — unknowns column by column
    assert np.all(harmonic(own.row) == harmonic(own.col))
    whole = hb.preconditioner_matrix(x, reach=None)   # the blocks it keeps are the whole's
    assert abs(whole.multiply(own != 0) - own).max() < 1e-12 * abs(own).max()


def test_the_jacobian_is_exact(model):
    """The condensed tangent through the samples against central differences of R."""
    hb = HarmonicBalance.of_modal(model, (1, 3))
    x = _random_orbit(model, hb, 1)
    v = _random_orbit(model, hb, 2)
    h = 1e-4
    fd = (hb.residual(x + h * v) - hb.residual(x - h * v)) / (2 * h)
    jv = hb.jacobian(x) @ v
    assert np.linalg.norm(jv - fd) < 1e-7 * np.linalg.norm(fd)
    # and the stretching derivative of the plate on two states at once
    plate = hb.plate
    y2, v2 = hb.at_samples(x)[:, :2], hb.at_samples(v)[:, :2]
    fd2 = (plate.stretching_force(y2 + h * v2) - plate.stretching_force(y2 - h * v2)) / (2 * h)
    assert np.allclose(plate.stretching_derivative(y2, v2), fd2, rtol=0,
                       atol=1e-7 * np.abs(fd2).max())


@pytest.fixture(scope="module")
def orbits(model, start):
    out = {}
    for h in ((1, 3), (1, 3, 5)):
        hb = HarmonicBalance.of_modal(model, h)
        out[h] = solve_harmonic_balance(hb, lifted_start(hb, start))
    return out


def _peak_nm(orbit):
    from dynamics.readouts import periodic_maxima

    t = np.linspace(0, orbit.problem.basis.period, 4096, endpoint=False)
    return np.array(periodic_maxima(orbit.problem.plate.probe @ orbit.sample(t) * 1e3))


def test_the_projected_stretching_tangent_is_the_tangent_applied_to_the_basis(model):
    """Φᵀ d f_nl(y) Φ as Gram matrices of the points' fields (what the Floquet multipliers
    take) against Φᵀ of the condensed tangent applied to each column of Φ."""
    hb = HarmonicBalance.of_modal(model, (1, 3))
    plate, phi = hb.plate, model.phi[:, :8]
    y = hb.at_samples(_random_orbit(model, hb, 4))[:, :3]
    gram = plate.projected_stretching_tangents(y, phi)
    applied = np.array([phi.T @ plate.stretching_derivative(y[:, k:k + 1], phi) for k in range(3)])
    assert np.abs(gram - applied).max() < 1e-12 * np.abs(applied).max()


@pytest.mark.slow
def test_the_full_plate_orbit_lies_on_the_modal_one_and_converges_in_harmonics(model, start,
                                                                               orbits):
    """coarse, δ′ = 0.1: the full plate's chiral orbit is the 34-mode modal orbit to the
    modal truncation (measured 4.3e-4 with 1, 3, 5), Newton converges in a few steps, and
    the 5th harmonic moves the amplitude by 5.5e-4 (the 7th moves it 3e-5 more:
    docs/steady_fem.md)."""
    from fem.steady import orbit_readout

    modal = orbit_readout(start, model).amplitude_nm
    amp = {h: _peak_nm(o) for h, o in orbits.items()}
    for o in orbits.values():
        assert o.converged and o.iterations <= 5 and o.residual < 1e-7
    a5 = amp[(1, 3, 5)]
    assert np.allclose(a5, modal, rtol=1e-3)
    h1 = orbits[(1, 3, 5)].centroid_harmonics_nm()[1]
    assert np.ptp(h1) < 1e-9 * h1[0]                          # chiral: equal regions
    assert 3e-4 < amp[(1, 3)][0] / a5[0] - 1 < 1e-3
    # the third harmonic at the centroids: the 1:3 resonance's share
    h3 = orbits[(1, 3, 5)].centroid_harmonics_nm()[3]
    assert 0.005 < h3[0] / a5[0] < 0.01


def test_the_orbit_is_an_orbit_of_the_plates_equations(orbits):
    """Between the AFT samples, the kept harmonics of M ÿ + C ẏ + f(y, t) vanish: the
    residual projected on a fine grid is the converged residual Newton reported (< 1e-7 of
    the elastic force): the AFT samples miss nothing the kept harmonics see."""
    o = orbits[(1, 3, 5)]
    hb, b = o.problem, o.problem.basis
    plate = hb.plate
    n = 96
    t = np.arange(n) * (b.period / n)
    c = o.coefficients
    y, v, a = (c @ b.values(t, k).T for k in range(3))
    r = np.column_stack([plate.mass @ a[:, k] + plate.damping @ v[:, k] + plate.force(y[:, k], t[k])
                         for k in range(n)])
    proj = ((2.0 / n) * r @ b.values(t)).ravel(order="F")
    assert np.linalg.norm(proj) < 2 * max(o.residual, 1e-12) * hb.scale(o.x)


def test_floquet_on_the_full_orbit_agrees_with_the_modal_orbit(model, start, orbits):
    """Stable, and the leading multipliers of the plate linearised about its own orbit
    (on the 34-mode basis) are the modal orbit's to the modal truncation."""
    mu = floquet_multipliers(orbits[(1, 3, 5)], model.phi)
    assert np.abs(mu).max() < 1
    assert np.allclose(np.abs(mu[:4]), np.abs(start.multipliers[:4]), atol=2e-3)


def test_the_chiral_orbits_tangents_follow_by_rotation_and_only_on_a_chiral_orbit(model,
                                                                                  orbits):
    """On the chiral orbit the samples after the first ring step T/2N, turned by one
    region, are the directly computed ones; a span that cuts a degenerate pair, or an orbit
    that is not chiral, gets None (every sample computed)."""
    import dataclasses

    from fem.plate_floquet import cycle_tangents, projected_tangents

    orbit, phi = orbits[(1, 3, 5)], model.phi[:, :12]
    ns = 12                                     # 2·5 + 1 rounded up to a multiple of N = 3
    turned = cycle_tangents(orbit, phi, ns)
    direct = projected_tangents(orbit, phi, np.arange(ns) * (0.5 * orbit.problem.basis.period / ns))
    assert np.abs(turned - direct).max() < 1e-10 * np.abs(direct).max()
    pair = np.flatnonzero(np.diff(model.sim.modes.omega_rad_per_us) < 1e-9 *
                          model.sim.modes.omega_rad_per_us[1:])[0]
    assert cycle_tangents(orbit, model.phi[:, :pair + 1], ns) is None       # half a doublet
    rng = np.random.default_rng(5)
    skewed = dataclasses.replace(orbit, x=orbit.x * (1 + 1e-3 * rng.standard_normal(orbit.x.size)))
    assert cycle_tangents(skewed, phi, ns) is None
    assert cycle_tangents(orbit, phi, 10) is None                           # not a multiple of N


@pytest.mark.slow
def test_the_response_about_the_full_plate_orbit_is_the_modal_orbits(model, start, orbits):
    """Hill's system about the harmonic-balance orbit (the plate's exact condensed tangent
    on the modal basis, fem.plate_response.orbit_hill) against the modal model's about its
    own orbit: the two orbits differ by ~0.05 %, their responses across the doublet by
    less than 1 % and their isolation by less than 0.05 dB."""
    from dynamics.hill import HillSystem
    from fem.plate_response import orbit_hill, residual_flexibility

    orbit = orbits[(1, 3, 5)]
    ports = model.ports()
    _, residual = residual_flexibility(orbit.problem.plate, ports, model.k0)
    w = np.linspace(54.0, 55.5, 13)
    full = orbit_hill(orbit, model.phi).response(w, ports.loads, ports.readout).direct
    p = start.problem
    modal = HillSystem.about(model, p.period, lambda t: start.sample(t)[: model.n], p.t0)
    mine = modal.response(w, model.ports().loads, model.ports().readout).direct
    assert np.abs(full - mine).max() < 0.01 * np.abs(mine).max()

    def iso(g):
        return 20 * np.log10(np.abs(g[:, 1, 0]) / np.abs(g[:, 0, 1]))
    assert np.abs(iso(full) - iso(mine)).max() < 0.05 and np.abs(iso(mine)).max() > 0.3
    assert residual.shape == (3, 3) and np.all(np.diag(residual) > 0)   # modes left out
