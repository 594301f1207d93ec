"""The compiled RK45 and DOP853 ensembles against scipy's solve_ivp, trajectory by trajectory."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from reduced.basin import BasinSettings, basin_radius, indicator
from reduced.ensemble import integrate_ensemble, uniform_times
from reduced.model import TrimerParams, trimer_rhs


@pytest.mark.parametrize("method, rtol, atol, t_end, agree", [
    ("RK45", 1e-6, 1e-9, 150.0, 1e-8), ("DOP853", 1e-6, 1e-9, 150.0, 1e-9),
    ("DOP853", 1e-11, 1e-14, 30.0, 1e-12)])     # the global fit's (fitting/global_fit.py)
def test_matches_solve_ivp_on_random_initial_conditions(method, rtol, atol, t_end, agree):
    p = TrimerParams(epsilon=0.06, delta=0.6, k=1.0)
    rng = np.random.default_rng(42)
    y0 = rng.standard_normal((6, 6)) * 0.7
    t = uniform_times(0.0, t_end, 0.1)
    res = integrate_ensemble(y0, p, (0, t_end), t, rtol=rtol, atol=atol, method=method)
    assert np.all(res.success)
    for i in range(len(y0)):
        ref = solve_ivp(trimer_rhs, (0, t_end), y0[i], t_eval=t, args=(p,), rtol=rtol,
                        atol=atol, method=method)
        # same algorithm step for step: agreement far inside the tolerance
        assert np.abs(ref.y - res.y[i]).max() < agree


def test_per_trajectory_parameters():
    plist = [TrimerParams(epsilon=e, delta=d, k=k, gamma=g)
             for e, d, k, g in [(0.01, 0.1, 1.0, None), (0.0, 0.6, 2.0, None), (0.05, 0.3, 0.5, 3.1)]]
    y0 = np.tile([0.1, -0.05, 0.02, 0.0, 0.1, -0.1], (3, 1))
    t = uniform_times(0.0, 80.0, 0.5)
    res = integrate_ensemble(y0, plist, (0, 80.0), t, rtol=1e-8, atol=1e-11)
    for i, p in enumerate(plist):
        ref = solve_ivp(trimer_rhs, (0, 80.0), y0[i], t_eval=t, args=(p,), rtol=1e-8, atol=1e-11)
        assert np.abs(ref.y - res.y[i]).max() < 1e-9


def test_bad_input():
    p = TrimerParams()
    with pytest.raises(ValueError, match="2N"):
        integrate_ensemble(np.zeros((2, 5)), p, (0, 1), [0.0, 1.0])
    with pytest.raises(ValueError, match="inside t_span"):
        integrate_ensemble(np.zeros((1, 6)), p, (0, 1), [0.0, 2.0])
    with pytest.raises(ValueError, match="method"):
        integrate_ensemble(np.zeros((1, 6)), p, (0, 1), [0.0, 1.0], method="LSODA")


def test_uniform_times_never_pass_the_end():
    t = uniform_times(1960.0, 2000.0, 0.02)
    assert t[0] == 1960.0 and t[-1] <= 2000.0 and len(t) == 2001


def test_basin_indicator_is_seeded_and_sensible():
    """Close to the chiral loop every sampled start converges, far from it some escape;
    the same seed draws the same starts, another seed other ones."""
    from reduced.basin import attractor_point, converged, sphere_points
    p = TrimerParams(epsilon=0.06, delta=0.6, k=1.0)
    s = BasinSettings(n_points=12, t_end=1000.0, seed=7)
    assert indicator(p, 0.05, s) == 0
    assert indicator(p, 3.0, s) == 1
    y = attractor_point(p)
    a, b = (sphere_points(y, 2.0, 12, np.random.default_rng(seed)) for seed in (7, 7))
    assert np.array_equal(a, b)
    assert not np.array_equal(a, sphere_points(y, 2.0, 12, np.random.default_rng(8)))
    assert np.allclose(np.linalg.norm(a - y, axis=1), 2.0)
    ok = converged(p, a, s)
    assert ok.any() and not ok.all()            # at p = 2 the basin's edge is crossed


def test_binary_search_follows_the_paper(monkeypatch):
    import reduced.basin as basin

    calls = []

    def fake(params, p, s, rng):
        calls.append(p)
        return int(p > 1.2345)
    monkeypatch.setattr(basin, "indicator", fake)
    res = basin_radius(TrimerParams(epsilon=0.06, delta=0.6, k=1.0))
    assert calls[0] == 2.5 and len(calls) == 8     # L/2, and n_eval = 8 for L = 5, ε_p = 0.01
    assert abs(res.p_basin - 1.2345) <= 0.01
