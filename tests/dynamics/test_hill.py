"""Hill's method: the closed-form linear response at δ = 0, reciprocity, equipartition,
and driven and Langevin transients of the pumped ring (docs/response.md)."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from dynamics.drive import Drive, Driven
from dynamics.hill import HillSystem
from dynamics.langevin import langevin
from dynamics.protocol import first_order_rhs
from dynamics.readouts import lock_in_many
from reduced.model import TrimerModel, TrimerParams
from reduced.steady import steady_state


def _hill(params, harmonics=8, positions=None, t0=0.0):
    return HillSystem.about(TrimerModel(params), 4 * np.pi / params.gamma_value, positions, t0,
                            harmonics)


@pytest.mark.parametrize("n", [3, 5])
def test_unpumped_response_is_reciprocal_and_the_closed_form(n):
    p = TrimerParams(epsilon=0.02, delta=0.0, k=0.7, n=n)
    w = np.linspace(1.5, 2.5, 41)
    g = _hill(p).response(w, np.eye(n), np.eye(n)).direct
    k = TrimerModel(p).tangent(np.zeros(n), 0.0)
    exact = np.array([np.linalg.inv(k - x ** 2 * np.eye(n) + 1j * x * p.epsilon * np.eye(n))
                      for x in w])
    assert np.abs(g - exact).max() <= 1e-8 * np.abs(exact).max()
    assert np.abs(g - g.transpose(0, 2, 1)).max() <= 1e-10 * np.abs(g).max()


def test_the_pump_makes_the_ring_nonreciprocal_through_its_sidebands():
    p = TrimerParams(epsilon=0.02, delta=0.03, k=1.0)
    w = np.linspace(1.95, 2.05, 21)
    g = _hill(p).response(w, np.eye(3), np.eye(3)).direct
    iso = 20 * np.log10(np.abs(g[:, 1, 0]) / np.abs(g[:, 0, 1]))
    assert np.abs(iso).max() > 1.0
    # without the sidebands the pump averages out: reciprocal again
    g0 = _hill(p, harmonics=0).response(w, np.eye(3), np.eye(3)).direct
    assert np.abs(g0 - g0.transpose(0, 2, 1)).max() <= 1e-10 * np.abs(g0).max()


def test_the_noise_spectrum_integrates_to_equipartition():
    p = TrimerParams(epsilon=0.02, delta=0.0, k=1.0)
    w = np.concatenate([np.linspace(0, 1.9, 2000), np.linspace(1.9, 2.1, 100_001)[1:],
                        np.linspace(2.1, 300, 60_000)[1:]])
    psd = _hill(p, harmonics=0).noise_psd(w, 1.0, np.eye(3))
    k = TrimerModel(p).tangent(np.zeros(3), 0.0)
    assert np.trapezoid(psd, w, axis=0) == pytest.approx(np.diag(np.linalg.inv(k)), rel=2e-4)


def _driven_response(model, z0, t0, omega, force, sidebands, big_omega, span):
    """The linear response at ω of a driven transient, by a lock-in once settled."""
    t = t0 + np.linspace(0, span, int(span * 20) + 1)
    sol = solve_ivp(first_order_rhs(Driven(model, [Drive(0, force, omega)], np.eye(3))),
                    (t[0], t[-1]), z0, method="DOP853", t_eval=t, rtol=1e-10, atol=1e-14)
    freqs = sorted({round(abs(omega + s * big_omega), 12) for s in sidebands} |
                   {k * big_omega for k in (1, 3, 5)})
    c = lock_in_many(sol.t, sol.y[:3], freqs, 0.4)
    return 2 * c[freqs.index(round(omega, 12))] / force


@pytest.mark.slow
def test_driven_transients_measure_the_hill_response_below_threshold_and_on_the_chiral_state():
    below = TrimerParams(epsilon=0.1, delta=0.1, k=1.0)
    w = 2.04
    hill = _hill(below).response([w], np.eye(3), np.eye(3)).direct[0, :, 0]
    got = _driven_response(TrimerModel(below), np.zeros(6), 0.0, w, 1e-4,
                           _hill(below).harmonics, below.gamma_value / 2, 400.0)
    assert np.abs(got) == pytest.approx(np.abs(hill), rel=1e-3)
    assert np.abs(np.angle(got / hill)).max() < 2e-3
    bare = _hill(below, harmonics=0).response([w], np.eye(3), np.eye(3)).direct[0, :, 0]
    assert np.abs(np.abs(bare) / np.abs(got) - 1).max() > 0.02       # the sidebands matter
    chiral = TrimerParams(epsilon=0.05, delta=0.4, k=1.0)
    orbit, _ = steady_state(chiral)
    pr = orbit.problem
    system = HillSystem.about(pr.model, pr.period, lambda t: orbit.sample(t)[:3], pr.t0)
    w = 1.93
    hill = system.response([w], np.eye(3), np.eye(3)).direct[0, :, 0]
    got = _driven_response(pr.model, orbit.z0, pr.t0, w, 1e-5, system.harmonics,
                           chiral.gamma_value / 2, 600.0)
    assert np.abs(got) == pytest.approx(np.abs(hill), rel=1e-3)
    assert np.abs(np.angle(got / hill)).max() < 2e-3


@pytest.mark.slow
def test_langevin_runs_reach_equipartition_and_the_linear_noise_spectrum():
    from scipy.signal import welch

    p = TrimerParams(epsilon=0.05, delta=0.0, k=1.0)
    model = TrimerModel(p)
    k0 = model.tangent(np.zeros(3), 0.0)
    step = np.pi / 2 / 50
    t = np.arange(0, 3000, 4 * step)
    x = langevin(model, np.zeros((6, 32)), t, 1e-6, step, k0, seed=4)[:3, :, len(t) // 10:]
    per_run = np.mean(x ** 2, axis=2) / 1e-6 / np.diag(np.linalg.inv(k0))[:, None]
    error = per_run.std(axis=1) / np.sqrt(per_run.shape[1])     # of the mean, ~1 %
    assert np.all(np.abs(per_run.mean(axis=1) - 1) < np.minimum(4 * error, 0.03))
    # pumped below threshold: the Welch PSD of the runs against Hill's
    pumped = p.with_(delta=0.08)
    x = langevin(TrimerModel(pumped), np.zeros((6, 64)), t, 1e-6, step, k0,
                 seed=5)[0, :, len(t) // 10:]
    f, s = welch(x, fs=1 / (4 * step), nperseg=8192, axis=-1)      # 50 % overlap
    w, s = 2 * np.pi * f, s.mean(axis=0) / (2 * np.pi)           # one-sided, per rad
    band = (w > 1.8) & (w < 2.2)                                 # the doublet, 66 bins
    ratio = s[band] / _hill(pumped).noise_psd(w[band], 1e-6, np.eye(3)[:1])[:, 0]
    sigma = 1 / np.sqrt(64 * (x.shape[-1] // 4096 - 1))          # a bin's relative error
    assert abs(ratio.mean() - 1) < 3 * sigma / np.sqrt(band.sum()) + 0.02   # + window leakage
    assert np.abs(ratio - 1).max() < 5 * sigma


def test_the_projected_band_is_the_dense_hill_system_and_stops_short_of_a_bad_answer():
    from scipy import sparse

    from dynamics.bounds import NotConverged
    from dynamics.hill import periodic_stiffness
    from dynamics.hill_band import BandHill

    p = TrimerParams(epsilon=0.02, delta=0.05, k=1.0, n=5)
    model = TrimerModel(p)
    period = 4 * np.pi / p.gamma_value
    k = periodic_stiffness(model, period, order=4)
    coefficients = {j: sparse.csr_matrix(k[j]) for j in range(-4, 5) if np.abs(k[j]).max() > 0}
    band = BandHill(sparse.identity(5), sparse.identity(5) * p.epsilon, coefficients,
                    k.omega, (-4, -2, 0, 2, 4))
    w = np.linspace(1.5, 2.5, 31)
    resp, psd, record = band.band(w, np.eye(5), np.eye(5), thermal_energy=1e-3)
    dense = HillSystem.about(model, period, harmonics=4)
    assert record["max_residual"] <= 1e-9
    exact = dense.response(w, np.eye(5), np.eye(5)).transfer
    assert np.abs(resp.transfer - exact).max() <= 1e-7 * np.abs(exact).max()
    assert psd == pytest.approx(dense.noise_psd(w, 1e-3, np.eye(5)), rel=1e-7)
    with pytest.raises(NotConverged, match="did not converge"):
        BandHill(band.mass, band.damping, coefficients, k.omega, band.harmonics,
                 tolerance=1e-300).band(w, np.eye(5), np.eye(5))
