"""The trimer extended by A1 singlets (reduced/extended.py): exact tangent, the
zero-coupling limit is the trimer, the chiral orbit is where its own transient settles,
and the mode-30-like coupling lowers the δ-doubling ratio."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from dynamics.protocol import first_order_rhs
from reduced.extended import (ExtendedModel, ExtendedParams, Singlet, chiral_steady_state,
                              predict_ratio)
from reduced.model import TrimerModel
from reduced.steady import steady_state
from singlethelpers import MODE30, TRIMER



def test_the_tangent_is_the_exact_derivative():
    m = ExtendedModel(ExtendedParams(TRIMER, (MODE30,), 0.1))
    rng = np.random.default_rng(1)
    q, dq = rng.normal(size=4), 1e-6 * rng.normal(size=4)
    fd = (m.force(q + dq, 0.3) - m.force(q - dq, 0.3)) / 2
    assert np.allclose(m.tangent(q, 0.3) @ dq, fd, rtol=1e-7, atol=1e-14)


def test_zero_coupling_is_the_trimer():
    free = Singlet(3.05, 0.0105)                         # no forcing, tuning or pump
    ext = ExtendedParams(TRIMER, (free,), 0.1)
    _, amp = chiral_steady_state(ext)
    _, trimer = steady_state(TRIMER)
    assert amp == pytest.approx(np.mean(trimer.amplitude), rel=1e-9)
    # trajectories: x identical to the trimer's, z stays at rest
    y0 = np.array([0.1, -0.05, 0.02, 0.0, 0.0, 0.03, -0.01, 0.0])
    t = np.linspace(0, 200, 401)
    a = solve_ivp(first_order_rhs(ExtendedModel(ext)), (0, 200), y0, t_eval=t, rtol=1e-10,
                  atol=1e-12)
    b = solve_ivp(first_order_rhs(TrimerModel(TRIMER)), (0, 200), np.delete(y0, [3, 7]),
                  t_eval=t, rtol=1e-10, atol=1e-12)
    assert np.abs(a.y[:3] - b.y[:3]).max() < 1e-8 and np.abs(a.y[3]).max() == 0.0


@pytest.mark.slow
def test_the_chiral_orbit_is_where_its_transient_settles():
    ext = ExtendedParams(TRIMER, (MODE30,), 0.1)
    orbit, amp = chiral_steady_state(ext)
    assert orbit.stable
    y0 = orbit.z0 * 1.05                                  # 5 % off the orbit
    t_end = 1500.0                                        # e^(−εt/2) ≈ 4e-4
    t = np.linspace(t_end - 2 * orbit.problem.period, t_end, 400)
    sol = solve_ivp(first_order_rhs(ExtendedModel(ext)), (0, t_end), y0, t_eval=t, rtol=1e-9,
                    atol=1e-11, method="DOP853")
    w = sol.y[:3] + MODE30.centroid_weight * sol.y[3]
    assert w.max(axis=1).mean() == pytest.approx(amp, rel=2e-4)


def test_the_singlet_lowers_the_doubling_ratio_as_the_plate_does():
    """Without z the ratio R*(2δ)/R*(δ) is the trimer's; the pump-coupled singlet below
    3ω, tuned towards it by the amplitude, lowers it (docs/modal.md: 1.4249 → 1.3877 in
    the plate's Galerkin models)."""
    plain = predict_ratio(ExtendedParams(TRIMER, (Singlet(3.0515, 0.0105),), 0.1), 2.0)
    coupled = predict_ratio(ExtendedParams(TRIMER, (MODE30,), 0.1), 2.0)
    assert coupled["stable"] and coupled["ratio"] < plain["ratio"] - 0.01


def test_without_singlets_the_prediction_is_the_papers_rule_exactly():
    """No regression where the plate has no resonant singlet (a 12-mode modal model)."""
    from fitting.predict import predict_extended, predict_steady_amplitude

    params = {"alpha": 0.0587, "delta": 0.0915, "epsilon": 0.0105, "omega": 1.0492}
    rule = predict_steady_amplitude(2.54, params, {"delta": 2.0})["R_star_nm"]
    assert predict_extended(2.54, params, [], 0.1, 2.0)["R_star_nm"] == rule
    free = {"omega_ratio": 3.05, "epsilon": 0.0105, "forcing": 0.0, "tuning": 0.0,
            "centroid_weight": 0.2, "pump_own_per_delta_prime": 0.0,
            "pump_neighbour_per_delta_prime": 0.0}
    assert predict_extended(2.54, params, [free], 0.1, 2.0)["R_star_nm"] == pytest.approx(rule, rel=1e-9)


def test_a_plates_resonance_factor_multiplies_the_rule():
    """With the plate's factor given, ``R_star_nm`` is the rule times it, and
    ``R_star_nm_singlets`` stays the trimer-and-singlets answer."""
    from fitting.predict import predict_extended, predict_steady_amplitude

    params = {"alpha": 0.0587, "delta": 0.0915, "epsilon": 0.0105, "omega": 1.0492}
    rule = predict_steady_amplitude(2.54, params, {"delta": 2.0})["R_star_nm"]
    own = predict_extended(2.54, params, [], 0.1, 2.0)
    given = predict_extended(2.54, params, [], 0.1, 2.0, resonance_factor=0.98)
    assert given["R_star_nm"] == pytest.approx(0.98 * rule, rel=1e-12)
    assert given["R_star_nm_singlets"] == own["R_star_nm_singlets"] == own["R_star_nm"] == rule
    assert given["resonance_factor"] == 0.98 and own["resonance_factor"] == 1.0


def test_the_compiled_kernel_integrates_the_extended_model():
    """reduced.ensemble (numba, the fit's integrator) against ExtendedModel.force through
    solve_ivp: two independent codings of the same equations."""
    from reduced.ensemble import integrate_ensemble

    ext = ExtendedParams(TRIMER, (MODE30, Singlet(3.17, 0.0105, 1.1e-3, 0.24, 0.03, -0.03,
                                                  0.008)), 0.1)
    y0 = np.array([0.3, -0.1, -0.15, 0.01, -0.02, 0.0, 0.2, -0.2, 0.03, 0.0])
    t = np.linspace(0, 300, 601)
    a = integrate_ensemble(y0[None], ext, (0, 300), t, rtol=1e-10, atol=1e-13).y[0]
    b = solve_ivp(first_order_rhs(ExtendedModel(ext)), (0, 300), y0, t_eval=t, rtol=1e-11,
                  atol=1e-14, method="DOP853").y
    assert np.abs(a - b).max() < 1e-7 * np.abs(b).max()
    # with no singlet the kernel is the trimer's, to the last bit
    plain = integrate_ensemble(np.delete(y0, [3, 4, 8, 9])[None], TRIMER, (0, 300), t).y
    same = integrate_ensemble(np.delete(y0, [3, 4, 8, 9])[None], ExtendedParams(TRIMER), (0, 300),
                              t).y
    assert np.array_equal(plain, same)
