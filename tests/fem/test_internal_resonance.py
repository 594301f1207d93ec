"""A-priori parameters of the 1:3 internal resonance (fem/internal_resonance.py) against
an independent path: the tangent stiffness of the full 34-mode modal model averaged over
its own chiral steady state."""
import numpy as np
import pytest

from studies.steadystates import modal_family, modal_model

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def setting():
    from fem.modal import discrete_parameters

    model = modal_model("coarse", 0.1, 34)
    return model, discrete_parameters(model.sim, with_internal_resonance=True)


def test_the_resonant_singlets_are_modes_30_and_33_and_the_amplitude_tunes_30_towards_3w(setting):
    model, par = setting
    entries = {e["mode"]: e for e in par["internal_resonance"]}
    assert set(entries) == {30, 33}
    w = np.sqrt(np.diag(model.k0))
    for i, e in entries.items():
        assert e["over_3omega1"] == pytest.approx(w[i] / (3 * model.sim.omega1), rel=1e-6)
        assert e["tuning"] > 0 and e["forcing"] > 0   # the chiral state stiffens and drives it
        assert abs(e["pump_own_per_delta_prime"]) > abs(e["pump_neighbour_per_delta_prime"]) > 0
    # at 2.5 nm the stiffening brings mode 30 (below 3ω1) closer and pushes 33 (above) away
    tuned = {i: np.sqrt(e["omega_ratio"] ** 2 + e["tuning"] * 2.5 ** 2) / (3 * par["omega"])
             for i, e in entries.items()}
    assert abs(tuned[30] - 1) < abs(entries[30]["over_3omega1"] - 1)
    assert abs(tuned[33] - 1) > abs(entries[33]["over_3omega1"] - 1)


def test_the_tuned_frequency_is_the_orbit_averaged_tangent(setting):
    """Ω_z,eff² = Ω_z² + tuning·r² against the mean over the δ′ = 0.1 orbit of the full
    model's tangent in mode 30's direction (every other mode's response included)."""
    from dynamics.periodic import solve_orbit
    from fem.steady import orbit_readout

    model, par = setting
    fam = modal_family(model, "delta-prime", "chiral")
    orbit = solve_orbit(fam.problem_at(fam.p0), fam.start)
    r = float(np.mean(orbit_readout(orbit, model)["amplitude_nm"]))
    t = orbit.problem.t0 + np.linspace(0, orbit.problem.period, 48, endpoint=False)
    q = orbit.sample(t)[: model.n]
    k30 = np.mean([model.stretch.jacobian(qi)[30, 30] for qi in q.T]) + model.k0[30, 30]
    tangent = np.sqrt(k30) / (3 * model.sim.omega1)
    e = next(e for e in par["internal_resonance"] if e["mode"] == 30)
    apriori = np.sqrt(e["omega_ratio"] ** 2 + e["tuning"] * r ** 2) / (3 * par["omega"])
    assert apriori == pytest.approx(tangent, abs=1e-3)
    assert apriori - e["over_3omega1"] > 5e-3      # the tuning is a real effect (~1 %)
