"""The periodic-orbit and continuation layer on oscillators with known answers."""
import numpy as np
import pytest

from dynamics.continuation import ContinuationSettings, continue_branch
from dynamics.periodic import OrbitBranch, OrbitProblem, solve_orbit


class Forced:
    """ẍ + 2ζẋ + x + βx³ = F cos Ωt, as a model with M = I (f = x + βx³ − F cos Ωt)."""

    def __init__(self, zeta=0.05, beta=0.0, force=1.0, omega=0.8):
        self.zeta, self.beta, self.f0, self.omega = zeta, beta, force, omega
        self.mass, self.damping = np.eye(1), np.array([[2 * zeta]])
        self.mass_damping, self.inertia_correction, self.norm_weights = 2 * zeta, None, np.ones(1)

    def force(self, x, t):
        return x + self.beta * x ** 3 - self.f0 * np.cos(self.omega * t)

    def tangent(self, x, t):
        return np.array([[1 + 3 * self.beta * x[0] ** 2]])


def _problem(m):
    return OrbitProblem(m, 2 * np.pi / m.omega)


def test_linear_forced_orbit_and_multipliers_are_exact():
    m = Forced()
    orbit = solve_orbit(_problem(m), np.zeros(2) + 0.1)
    amp = 1 / np.hypot(1 - m.omega ** 2, 2 * m.zeta * m.omega)
    from dynamics.readouts import periodic_maxima
    t = np.linspace(0, 2 * np.pi / m.omega, 4000, endpoint=False)
    assert periodic_maxima(orbit.sample(t)[0])[0] == pytest.approx(amp, rel=1e-8)
    # ẋ + … = 0: the free motion decays as e^{−ζt}: |μ| = e^{−ζT} for both multipliers
    assert np.allclose(np.abs(orbit.multipliers), np.exp(-m.zeta * 2 * np.pi / m.omega), rtol=1e-8)
    assert orbit.stable and orbit.iterations <= 3        # linear: Newton converges at once


@pytest.mark.slow
def test_duffing_resonance_curve_has_two_folds_and_an_unstable_middle():
    """The hardening Duffing oscillator's response to Ω: the continuation finds the two
    folds of the hysteresis loop, the middle part unstable, with real multipliers
    crossing +1 there; the folds lie where the harmonic-balance curve turns (to 2 %)."""
    m = Forced(zeta=0.05, beta=0.4, force=0.2, omega=0.9)

    def problem_at(w):
        return _problem(Forced(zeta=0.05, beta=0.4, force=0.2, omega=w))
    orbits = OrbitBranch(problem_at, 0.5, 0.9)
    start = orbits.start(np.array([0.5, 0.0]), 0.9)
    second = orbits.start(start, 0.905)
    branch = continue_branch(orbits, (start, 0.9), (second, 0.905), (0.9, 1.8),
                             ContinuationSettings(step=0.05))
    assert len(branch.folds) == 2
    lo, hi = sorted(branch.folds)
    stable = {round(p.parameter, 6): p.stable for p in branch.points}
    assert not all(stable.values()) and len(branch.bifurcations) == 2
    # harmonic balance: a[(1 − Ω² + ¾βa)² + (2ζΩ)²] = F², a = A²: three amplitudes
    # between its two folds, one outside
    omegas = np.linspace(0.9, 1.8, 9001)

    def count(w):
        c, d = 1 - w ** 2, 2 * m.zeta * w
        r = np.roots([9 / 16 * m.beta ** 2, 1.5 * m.beta * c, c * c + d * d, -m.f0 ** 2])
        return int(np.sum((np.abs(r.imag) < 1e-9) & (r.real > 0)))
    three = omegas[[count(w) == 3 for w in omegas]]
    assert lo == pytest.approx(three.min(), rel=0.02) and hi == pytest.approx(three.max(), rel=0.02)
    assert lo < hi and all(abs(b["crossing"]) > 1 and abs(np.angle(b["crossing"])) < 1e-6
                           for b in branch.bifurcations)


def test_a_flow_past_its_evaluation_bound_stops_naming_it():
    """A flow that would run on (here: a bound far below what DOP853 needs) stops with
    NotConverged naming the bound, instead of running unbounded."""
    from dynamics.bounds import NotConverged
    from dynamics.periodic import flow

    m = Forced()
    with pytest.raises(NotConverged, match="more than 50 evaluations"):
        flow(m, np.array([0.1, 0.0]), 0.0, 200.0, max_evaluations=50)
    z1, _, nfev, _ = flow(m, np.array([0.1, 0.0]), 0.0, 1.0, max_evaluations=10_000)
    assert 0 < nfev <= 10_000 and np.all(np.isfinite(z1))


def test_newton_that_stagnates_stops_early_with_its_residual(monkeypatch):
    """G(z) − z = (z0² + 1, z1) has no root: Newton wanders without halving its residual
    and stops after STAGNATION's window, long before max_iterations, naming the residual."""
    import dynamics.periodic as periodic
    from dynamics.bounds import NotConverged

    calls = []

    def shoot(problem, z, jacobian=True, rtol=None):
        calls.append(1)
        return (np.array([z[0] ** 2 + 1, z[1]]), np.diag([2 * z[0], 1.0]), 10)
    monkeypatch.setattr(periodic, "shoot", shoot)
    with pytest.raises(NotConverged, match="stagnated at relative residual"):
        solve_orbit(_problem(Forced()), np.array([0.5, 0.0]), max_iterations=200)
    window = periodic.STAGNATION[0]
    # ≤ window + 1 iterations of ≤ 11 line-search shots and a renewed Jacobian
    assert len(calls) <= (window + 2) * 12


def test_a_fall_to_the_zero_state_is_not_stagnation():
    """Newton falling to z = 0 (a linear, unforced, damped oscillator: the zero state is
    its only orbit) converges in the absolute residual although its residual relative to
    |z| stays of order one; the family, not the solver, refuses the zero state."""
    m = Forced(force=0.0)
    orbit = solve_orbit(_problem(m), np.array([0.3, 0.1]))
    assert np.linalg.norm(orbit.z0) < 1e-12
