"""Steady states of the discrete trimer without transients, against the closed forms in
their limit, against transients, and the symmetry reduction against the full period."""
import numpy as np
import pytest
from scipy.optimize import brentq

from dynamics.periodic import OrbitProblem, solve_orbit
from reduced import steady as rs
from reduced.averaging import (fixed_point_amplitude, gamma_min, unstable_fixed_point_amplitude,
                               delta_gamma_star)
from reduced.ensemble import integrate_ensemble, uniform_times
from reduced.floquet import floquet
from reduced.model import TrimerModel, TrimerParams, chiral_state

BASE = TrimerParams(epsilon=0.01, delta=0.1, k=1.0)


def test_closed_forms_hold_where_averaging_applies():
    """δ = 1e-4, ε = 1e-5: the orbit's amplitude is r* (eq:trimerfp) to 1e-6, and the zero
    state loses stability at γ_min (eq:minshift) to 1e-6 of γ; at larger δ the errors grow
    in proportion to δ (the averaging error)."""
    errors = []
    for d in (1e-2, 1e-3, 1e-4):
        p = TrimerParams(epsilon=d / 10, delta=d, k=1.0)
        _, read = rs.steady_state(p)
        errors.append(abs(read.amplitude[0] / fixed_point_amplitude(p) - 1))
        edge = brentq(lambda g: floquet(p.with_(gamma=g)).max_abs_multiplier - 1,
                      2 * p.omega - 2 * d, 2 * p.omega - 1e-9 * d, xtol=1e-15)
        assert abs(edge - gamma_min(p)) < 1e-6 * gamma_min(p)
    assert errors[-1] < 1e-6
    assert errors[0] / errors[1] == pytest.approx(10, rel=0.1)


def test_the_orbit_is_where_the_transient_settles():
    """(At the paper's rtol 1e-6 the transient itself reads 6e-6 low: the tight one agrees.)"""
    from reduced.floquet import amplified_mode
    orbit, read = rs.steady_state(BASE)
    end = _settles(BASE, amplified_mode(BASE, 0.1), 20000.0)
    assert np.allclose(read.amplitude, end, rtol=1e-7)
    assert np.allclose(read.phase_steps_rad, -2 * np.pi / 3, atol=1e-9)
    assert orbit.stable and orbit.iterations <= 5


def test_symmetry_reduced_and_full_period_shooting_agree():
    """The chiral orbit found over T/6 is an orbit of the whole period, and its
    full-period multipliers are the sixth powers of the reduced map's."""
    reduced, _ = rs.steady_state(BASE)
    full = solve_orbit(rs.orbit_problem(BASE, "non-chiral"), reduced.z0 * 1.01)
    assert np.allclose(full.z0, reduced.z0, rtol=1e-8, atol=1e-10)
    assert np.allclose(np.sort(np.abs(full.multipliers)), np.sort(np.abs(reduced.multipliers)),
                       rtol=1e-6)
    assert rs.chiral_symmetry(3) @ np.array([1.0, 2.0, 3.0]) == pytest.approx([-2.0, -3.0, -1.0])


def _settles(p, y0, t_end):
    """The refined peak amplitudes over the final 50 time units of a tight transient."""
    from dynamics.readouts import steady_amplitudes
    t = uniform_times(t_end - 50.0, t_end, 0.05)
    y = integrate_ensemble(y0[None], p, (0.0, t_end), t, rtol=1e-9, atol=1e-12).y[0, :3]
    amp = steady_amplitudes(t, y, fraction=1.0, settled=[True] * 3)
    return np.array(amp)


def test_transients_stay_near_stable_orbits_and_leave_unstable_ones():
    """Above the window (γ > γ+), beside the stable chiral orbit r* there is the unstable
    one r̃* (eq:unstablefixedampalpha): started a hair off each, the first stays, the
    second leaves (for r*, or for the zero state)."""
    p = BASE.with_(gamma=2 * BASE.omega + 2 * delta_gamma_star(BASE))
    stable, sr = rs.steady_state(p)
    r_u = unstable_fixed_point_amplitude(p)
    c_u = 0.5 * np.arcsin(2 * p.omega * p.epsilon / p.delta)     # the other root of sin 2c
    unstable = solve_orbit(rs.orbit_problem(p), chiral_state(r_u, c_u, p))
    assert stable.stable and not unstable.stable
    kick = 1e-4 * np.random.default_rng(0).standard_normal(6)
    end_s = _settles(p, stable.z0 + kick, 4000.0)
    end_u = _settles(p, unstable.z0 + kick, 4000.0)
    assert np.allclose(end_s, sr.amplitude, rtol=1e-3)
    u_amp = np.abs(unstable.z0[:3]).max()
    assert np.all(np.abs(end_u - u_amp) > 0.1 * u_amp)
    assert isinstance(unstable.problem.model, TrimerModel) and isinstance(unstable.problem, OrbitProblem)
