"""Newmark and generalized-α on problems with known answers."""
import numpy as np
import pytest
from scipy import sparse

from dynamics.integrators import (GeneralizedAlpha, Newmark, discrete_frequency, spectral_radius)
from dynamics.linsolve import Factorized


class Oscillator:
    """ẍ + 2ζω ẋ + ω² x + c x³ = 0 as a 1-dof sparse problem."""

    def __init__(self, omega=1.0, zeta=0.0, cubic=0.0):
        self.omega, self.cubic = omega, cubic
        self.mass = sparse.csr_matrix([[1.0]])
        self.damping = sparse.csr_matrix([[2 * zeta * omega]])
        self.mass_damping, self.inertia_correction = None, None
        self.norm_weights = np.ones(1)

    def force(self, x, t):
        return self.omega ** 2 * x + self.cubic * x ** 3

    def tangent(self, x, t):
        return sparse.csr_matrix([[self.omega ** 2]])


def run(integrator, problem, x0, v0, dt, n):
    factor = Factorized(integrator.step_matrix(problem, np.zeros(1), 0.0, dt)).solve
    s = integrator.init(problem, np.array([x0]), np.array([v0]), 0.0,
                        lambda b: b / problem.mass.diagonal())
    xs = [s.x[0]]
    for _ in range(n):
        s = integrator.step(problem, s, dt, factor, tol=1e-12)
        xs.append(s.x[0])
    return np.array(xs), s


METHODS = [Newmark(), GeneralizedAlpha(0.8), GeneralizedAlpha(0.5)]


@pytest.mark.parametrize("integ", METHODS, ids=["trapezoidal", "galpha0.8", "galpha0.5"])
def test_damped_sdof_second_order(integ):
    zeta, w = 0.05, 2.0
    wd = w * np.sqrt(1 - zeta ** 2)
    exact = lambda t: np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta * w / wd * np.sin(wd * t))  # noqa: E731
    errs = []
    for n in (200, 400, 800):
        xs, s = run(integ, Oscillator(w, zeta), 1.0, 0.0, 10.0 / n, n)
        errs.append(abs(s.x[0] - exact(10.0)))
    assert errs[-1] < 1e-3
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 1.9)


@pytest.mark.parametrize("rho", [0.0, 0.5, 0.8, 1.0])
def test_spectral_radius_tends_to_rho_inf(rho):
    assert spectral_radius(GeneralizedAlpha(rho), 1e5) == pytest.approx(rho, abs=1e-3)
    assert spectral_radius(GeneralizedAlpha(rho), 1e-3) == pytest.approx(1.0, abs=1e-6)


def test_trapezoidal_conserves_energy_of_linear_oscillator():
    integ, p = Newmark(), Oscillator(3.0)
    factor = Factorized(integ.step_matrix(p, np.zeros(1), 0.0, 0.05)).solve
    s = integ.init(p, np.array([1.0]), np.array([0.5]), 0.0, lambda b: b)
    e0 = 0.5 * s.v[0] ** 2 + 4.5 * s.x[0] ** 2
    for _ in range(2000):
        s = integ.step(p, s, 0.05, factor, tol=1e-12)
    assert 0.5 * s.v[0] ** 2 + 4.5 * s.x[0] ** 2 == pytest.approx(e0, rel=1e-10)


@pytest.mark.parametrize("integ", [Newmark(), GeneralizedAlpha(0.8)], ids=["trap", "galpha"])
def test_period_elongation_matches_discrete_frequency(integ):
    w, n_per = 1.0, 12
    dt = 2 * np.pi / w / n_per
    xs, _ = run(integ, Oscillator(w), 1.0, 0.0, dt, 60 * n_per)
    t = dt * np.arange(len(xs))
    up = np.flatnonzero((xs[:-1] < 0) & (xs[1:] >= 0))
    tc = t[up] - xs[up] * dt / (xs[up + 1] - xs[up])
    measured = 2 * np.pi / np.mean(np.diff(tc))
    assert measured == pytest.approx(discrete_frequency(integ, w, dt), rel=2e-4)
    if isinstance(integ, Newmark):  # the trapezoidal rule's closed form
        assert discrete_frequency(integ, w, dt) == pytest.approx(2 / dt * np.arctan(w * dt / 2), rel=1e-12)


def _period(xs, dt):
    up = np.flatnonzero((xs[:-1] < 0) & (xs[1:] >= 0))
    tc = dt * up - xs[up] * dt / (xs[up + 1] - xs[up])
    return np.mean(np.diff(tc))


@pytest.mark.parametrize("cubic", [0.5, 2.0])
def test_frozen_tangent_newton_on_duffing_gives_the_exact_period(cubic):
    """Modified Newton (the linear tangent, frozen) converges for a hardening oscillator,
    and the trapezoidal rule rings it at the exact Duffing period
    T = 4K(m)/√(1 + cA²), m = cA²/(2(1 + cA²)) (x(0) = A = 1, ẋ(0) = 0)."""
    from scipy.special import ellipk

    dt = 0.01
    xs, s = run(Newmark(), Oscillator(1.0, cubic=cubic), 1.0, 0.0, dt, 4000)
    assert s.iterations < 12
    exact = 4 * ellipk(cubic / (2 * (1 + cubic))) / np.sqrt(1 + cubic)
    assert _period(xs, dt) == pytest.approx(exact, rel=2e-4)


def test_bad_parameters():
    with pytest.raises(ValueError):
        GeneralizedAlpha(1.5)
    with pytest.raises(ValueError):
        Newmark(beta=0.0)


@pytest.mark.parametrize("integ", [Newmark(), GeneralizedAlpha(0.9)], ids=["trap", "galpha0.9"])
def test_prewarp_factors_give_exact_discrete_frequencies(integ):
    from dynamics.integrators import prewarp_factors
    dt = 2 * np.pi / 50
    omegas = np.array([1.0, 2.5, 3.02])
    c = prewarp_factors(integ, omegas, dt)
    assert np.all(c > 0)
    for w, ck in zip(omegas, c):
        assert discrete_frequency(integ, w / np.sqrt(1 - ck), dt) == pytest.approx(w, rel=1e-12)


def test_low_rank_updated_solve_is_the_woodbury_inverse():
    from dynamics.lowrank import LowRankUpdated
    rng = np.random.default_rng(1)
    s0 = np.diag(rng.uniform(5, 10, 30))
    b = rng.standard_normal((30, 4))
    d = rng.uniform(0.1, 0.5, 4)
    solve = LowRankUpdated(lambda r: np.linalg.solve(s0, r), b, d)
    rhs = rng.standard_normal(30)
    assert np.allclose(solve(rhs), np.linalg.solve(s0 - b @ np.diag(d) @ b.T, rhs), rtol=1e-12)


def test_algorithmic_damping_vanishes_for_the_trapezoidal_rule_and_scales_as_the_cube():
    """Generalized-α's added decay rate: 0 at ρ∞ = 1, third order in ωΔt below it (a
    second-order scheme dissipates at (ωΔt)³ relative), and −ln ρ∞/Δt as ωΔt → ∞."""
    from dynamics.integrators import GeneralizedAlpha, algorithmic_damping

    assert abs(algorithmic_damping(GeneralizedAlpha(1.0), 1.0, 0.1)) < 1e-12
    ga = GeneralizedAlpha(0.75)
    rates = [algorithmic_damping(ga, 1.0, dt) / 1.0 for dt in (0.02, 0.01)]
    # rate·Δt ∝ (ωΔt)⁴ ⇒ the rate ∝ Δt³: halving Δt divides it by 8
    assert rates[0] / rates[1] == pytest.approx(8.0, rel=0.01)
    assert algorithmic_damping(ga, 1e6, 1.0) == pytest.approx(-np.log(0.75), rel=1e-3)
