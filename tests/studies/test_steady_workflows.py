"""The modal model's steady-state workflows (studies/families.py, studies/tongues.py) against transients:
the tongue's threshold, and the stability along the 1:3 resonance loop (coarse)."""
import numpy as np
import pytest

from fem.modal import modal_model


@pytest.fixture(scope="module")
def model():
    return modal_model("coarse", 0.1, modes=12)


def _growth(model, delta_prime):
    from fem.modal import simulate_modal
    cfg = model.sim.cfg.replace(duration_us=12.0, initial="ccw", initial_amplitude_nm=0.01,
                                initial_rotation_deg=45.0, delta_prime=delta_prime,
                                nonlinear=False)
    run = simulate_modal(cfg, n_modes=model.n, progress=False)
    t, w = run.time_us, np.abs(run.w_nm).max(axis=0)
    env = [w[(t >= a) & (t < a + 0.5)].max() for a in (6.0, 11.5)]
    return np.log(env[1] / env[0]) / 5.5


@pytest.mark.slow
def test_the_tongue_threshold_is_where_linear_transients_turn_from_decay_to_growth(model):
    from studies.tongues import ModalTongue, tongue
    th = tongue(ModalTongue("coarse", 12), [1.0], [0.01, 0.1])["rows"][0]["threshold_delta_prime"]
    below, above = 0.9 * th, 1.1 * th
    g_lo, g_hi = _growth(model, below), _growth(model, above)
    assert g_lo < 0 < g_hi
    crossing = below - g_lo * (above - below) / (g_hi - g_lo)   # the rate is linear in δ′
    assert crossing == pytest.approx(th, rel=0.01)


@pytest.mark.slow
def test_transients_stay_on_stable_parts_of_the_resonance_loop_and_leave_its_middle():
    """34 modes: the loop of the 1:3 internal resonance (folds at δ′ ≈ 0.171 and 0.212 on
    `coarse`). Started on a stable point a transient stays; on the unstable middle it
    leaves (within a few µs: |μ| ≈ 1.07 a period)."""
    from scipy.integrate import solve_ivp

    from dynamics.continuation import ContinuationSettings
    from fem.modal_rhs import compiled_rhs
    from reduction.starts import modal_family
    from dynamics.orbit_branches import continuation
    m = modal_model("coarse", 0.19)
    # steps of 0.08: the turn control still puts 51 points round the loop (folds as with 0.04)
    curve = continuation(modal_family(m), 0.23,
                         ContinuationSettings(step=0.08), bounds=(0.15, 0.23))
    rows, states = curve["rows"], curve["states"]
    assert len(curve["folds"]) == 2 and not all(r["stable"] for r in rows)
    middle = [i for i, r in enumerate(rows) if not r["stable"]]
    for i, should_stay in ((0, True), (middle[len(middle) // 2], False)):
        model = m.with_pump(delta_prime=rows[i]["parameter"])
        kick = 1e-4 * np.abs(states[i]).max() * np.random.default_rng(2).standard_normal(2 * m.n)
        t = np.arange(0.0, 10.0, 0.01)
        sol = solve_ivp(compiled_rhs(model), (0.0, t[-1]), states[i] + kick, method="DOP853", t_eval=t,
                        rtol=1e-8, atol=1e-12)   # the outcome is the same as at 1e-9 / 1e-15
        late = 1e3 * np.abs(model.probe @ sol.y[: m.n, t > 9.0]).max(axis=1)
        stayed = np.allclose(late, rows[i]["amplitude"], rtol=2e-3)
        assert stayed == should_stay, (rows[i], late)
