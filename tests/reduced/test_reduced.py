"""The discrete trimer: closed forms of the averaged theory against full numerics."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from reduced import averaging as av
from reduced import conserved as cq
from dynamics.readouts import delta_phi_max
from reduced.ensemble import integrate_ensemble
from reduced.floquet import floquet
from reduced.model import TrimerParams, chiral_state, trimer_rhs
from reduced.perturb import fixed_point_by_newton, perturbative_fixed_point
from reduced.trajectory import trajectory

BASE = TrimerParams(epsilon=0.01, delta=0.1, k=1.0)


def test_threshold_matches_the_paper():
    assert av.gamma_min(BASE) == pytest.approx(3.97708, abs=1e-5)  # the paper truncates 3.9770871
    assert BASE.omega == 2.0 and BASE.gamma_value == 4.0


def test_fixed_amplitude_forms_agree_on_resonance():
    r = av.fixed_point_amplitude(BASE)
    assert r == pytest.approx(np.sqrt(2 / 3) * (0.1 ** 2 - (4 * 0.01) ** 2) ** 0.25, rel=1e-14)
    # α rescales lengths: r* ∝ 1/√α
    assert av.fixed_point_amplitude(BASE.with_(alpha=4.0)) == pytest.approx(r / 2, rel=1e-14)
    # below threshold there is no steady state
    assert np.isnan(av.fixed_point_amplitude(BASE.with_(epsilon=0.05)))


def test_full_trimer_reaches_r_star_and_stays_chiral():
    tr = trajectory(BASE, t_end=10000.0)
    r = av.fixed_point_amplitude(BASE)
    assert np.all(np.abs(tr.steady_amplitude / r - 1) < 5e-3)
    assert tr.delta_phi_max < 1e-3
    assert np.allclose(tr.phase_steps, -2 * np.pi / 3, atol=1e-3)


def test_reduced_equation_converges_to_fixed_point():
    t = np.linspace(0, 3000, 3001)
    a = av.integrate_reduced(BASE, 0.01 + 0.0j, t)
    assert 2 * abs(a[-1]) == pytest.approx(av.fixed_point_amplitude(BASE), rel=1e-6)
    # with Δγ ≠ 0 the amplitude settles on eq:fixedamp while the phase turns at Δγ/2
    p = BASE.with_(gamma=4.01)
    a = av.integrate_reduced(p, 0.05 + 0.05j, np.linspace(0, 4000, 4001))
    assert 2 * abs(a[-1]) == pytest.approx(av.fixed_point_amplitude(p), rel=1e-6)


def test_ansatz_reduces_complex_averaged_equations_to_the_reduced_one():
    rng = np.random.default_rng(3)
    a = complex(*rng.standard_normal(2)) * 0.3
    for t in (0.0, 1.7):
        p = BASE.with_(gamma=4.02)
        aj = a * np.exp(-2j * np.pi * np.arange(3) / 3)
        full = av.complex_averaged_rhs(t, aj, p)
        assert np.allclose(full, av.reduced_rhs(t, a, p) * np.exp(-2j * np.pi * np.arange(3) / 3))


def test_ringdown_frequency_and_damping_from_linearisation():
    p = TrimerParams(epsilon=0.06, delta=0.6, k=1.0)
    rc = np.array([av.fixed_point_amplitude(p), av.fixed_point_phase(p)])
    assert np.allclose(av.real_reduced_rhs(0, rc, p), 0, atol=1e-14)
    h = 1e-7
    jac = np.column_stack([(av.real_reduced_rhs(0, rc + h * e, p)
                            - av.real_reduced_rhs(0, rc - h * e, p)) / (2 * h) for e in np.eye(2)])
    lam = np.linalg.eigvals(jac)
    assert np.allclose(sorted(lam.real), [-p.epsilon / 2] * 2, atol=1e-7)
    # eq:bphase: natural frequency Ω_rd, damping ε/2, so it rings at √(Ω_rd² − ε²/4)
    assert np.abs(lam.imag).max() == pytest.approx(av.ringdown_damped_frequency(p), rel=1e-6)
    assert av.ringdown_frequency(p) ** 2 == pytest.approx(
        np.abs(lam.imag).max() ** 2 + (p.epsilon / 2) ** 2, rel=1e-6)


def test_growth_rate_floquet_averaging_and_full_trajectory():
    p = BASE
    res = floquet(p)
    assert res.growth_rates[0] == pytest.approx(av.growth_rate(p), rel=1e-3)
    # early growth of the full trimer from a small amplified mode (still linear at t = 300)
    from reduced.floquet import amplified_mode
    tr = trajectory(p, amplified_mode(p, 1e-4), t_end=300.0, dt=0.01, window=10.0)
    env = [np.abs(tr.y[0, (tr.t >= t0) & (tr.t < t0 + 2 * np.pi)]).max() for t0 in (20.0, 220.0)]
    measured = np.log(env[1] / env[0]) / 200.0
    assert measured == pytest.approx(res.growth_rates[0], rel=0.02)


def test_floquet_structure_undamped():
    res = floquet(BASE.with_(epsilon=0.0))
    rho = np.abs(res.multipliers)
    assert rho[0] * rho[-1] == pytest.approx(1.0, rel=1e-8)   # amplified × attenuated
    assert np.allclose(rho[1:-1], 1.0, atol=1e-8)              # the four non-resonant modes
    lo, hi = av.gamma_window(BASE)
    assert floquet(BASE.with_(gamma=lo - 0.004)).max_abs_multiplier < 1
    assert floquet(BASE.with_(gamma=lo + 0.004)).max_abs_multiplier > 1
    assert floquet(BASE.with_(gamma=hi - 0.004)).max_abs_multiplier > 1
    assert floquet(BASE.with_(gamma=hi + 0.004)).max_abs_multiplier < 1


@pytest.mark.parametrize("r0_frac", [0.2, 0.6, 0.9, 1.2, 1.6])
def test_elliptic_and_quadrature_periods_agree(r0_frac):
    p = BASE.with_(epsilon=0.0, delta=0.6)
    r0 = r0_frac * np.sqrt(4 * p.delta / 3)
    C = cq.conserved_quantity(r0, np.pi / 2, p)
    assert (C < 0) == (r0_frac < 1)
    assert cq.period_elliptic(C, p) == pytest.approx(cq.period_quadrature(C, p), rel=1e-10)


def test_small_orbit_period_limit():
    p = BASE.with_(epsilon=0.0)
    r_star = np.sqrt(2 * p.delta / 3)
    C = cq.conserved_quantity(r_star * (1 + 1e-4), np.pi / 2, p)
    assert cq.period_elliptic(C, p) == pytest.approx(cq.linear_period(p), rel=1e-6)


def test_conserved_quantity_constant_along_reduced_trajectories():
    p = TrimerParams(epsilon=0.0, delta=0.6, k=1.0)
    for r0, c0 in [(0.3, np.pi / 2), (0.9, 1.0), (1.2, np.pi / 2)]:
        sol = solve_ivp(av.real_reduced_rhs, (0, 200), [r0, c0], args=(p,), rtol=1e-12,
                        atol=1e-14, method="DOP853", dense_output=True)
        r, c = sol.sol(np.linspace(0, 200, 500))
        C = cq.conserved_quantity(r, c, p)
        assert np.abs(C - C[0]).max() < 1e-10


def test_period_extracted_from_full_undamped_trajectory():
    p = TrimerParams(epsilon=0.0, delta=0.1, k=1.0)
    r0 = 0.5 * np.sqrt(4 * p.delta / 3)
    predicted = cq.period_quadrature(cq.conserved_quantity(r0, np.pi / 2, p), p)
    t = np.arange(0, 4.5 * predicted, 0.1)
    res = integrate_ensemble(chiral_state(r0, np.pi / 2, p)[None], p, (0, t[-1]), t,
                             rtol=1e-7, atol=1e-10)
    T = cq.extracted_period(t, res.y[0, 0], cutoff=4 * 2 * np.pi / predicted)
    assert T == pytest.approx(predicted, rel=0.02)


def test_level_curves_and_separatrix():
    p = TrimerParams(epsilon=0.0, delta=0.6, k=1.0)
    c = np.linspace(0.3, 2.8, 50)
    for C in (-0.002, 0.003):
        for branch in (+1, -1):
            r = cq.level_curve(C, c, p, branch)
            ok = np.isfinite(r)
            assert np.allclose(cq.conserved_quantity(r[ok], c[ok], p), C, atol=1e-14)
    r = cq.separatrix(c, p)
    ok = np.isfinite(r)
    assert np.allclose(cq.conserved_quantity(r[ok], c[ok], p), 0.0, atol=1e-14)


def test_delta_phi_max_formula():
    assert delta_phi_max(0.0) == 0.0
    # one phase moved by Δ from an even spacing gives |Σ e^{iφ}| = |e^{iΔ} − 1| = 2 sin(Δ/2)
    d = 0.1
    assert delta_phi_max(2 * np.sin(d / 2)) == pytest.approx(d, rel=1e-12)


def test_small_k_perturbation_theory_matches_the_exact_fixed_point():
    from reduced.perturb import ANSATZ_OFFSETS, decoupled_fixed_point

    r0, c0 = decoupled_fixed_point(0.1, 0.01)
    errors = []
    for k in (0.0005, 0.001):
        r_p, phi_p = perturbative_fixed_point(k, 0.1, 0.01)
        r_n, phi_n = fixed_point_by_newton(k, 0.1, 0.01)
        err = max(np.abs(r_p - r_n).max(), np.abs(phi_p - phi_n).max())
        shift = max(np.abs(r_n - r0).max(), np.abs(phi_n - ANSATZ_OFFSETS - c0).max())
        assert err < 0.03 * shift               # the first-order term carries the shift
        errors.append(err)
    assert 3.0 < errors[1] / errors[0] < 5.0   # and the theory errs at O(k²)


def test_five_ring_amplifies_its_travelling_mode_at_the_averaged_rate():
    p = TrimerParams(epsilon=0.01, delta=0.1, k=1.0, n=5)
    assert p.mode_number == 2 and p.phase_step == pytest.approx(-4 * np.pi / 5)
    assert p.omega == pytest.approx(np.sqrt(1 + 2 * (1 - np.cos(4 * np.pi / 5))))
    assert floquet(p).growth_rates[0] == pytest.approx(av.growth_rate(p), rel=2e-3)
    # and the full nonlinear ring settles on the same r* with the chiral phase step
    tr = trajectory(p, t_end=8000.0)
    assert np.allclose(tr.steady_amplitude, av.fixed_point_amplitude(p), rtol=5e-3)
    assert np.allclose(tr.phase_steps, p.phase_step, atol=1e-3)


def test_rhs_batch_and_single_agree():
    rng = np.random.default_rng(0)
    y = rng.standard_normal((6, 4))
    batch = trimer_rhs(0.3, y, BASE)
    assert np.allclose(batch, np.column_stack([trimer_rhs(0.3, y[:, i], BASE) for i in range(4)]))


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError):
        TrimerParams(n=4)
    with pytest.raises(ValueError):
        TrimerParams(epsilon=-0.1)
