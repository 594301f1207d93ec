"""A-priori parameters of the 1:3 internal resonance (fem/internal_resonance.py) against
an independent path: the tangent stiffness of the full 34-mode modal model averaged over
its own chiral steady state."""
import numpy as np
import pytest

from fem.modal import modal_model
from reduction.starts import apriori_chiral_start

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def setting():
    from reduction.parameters import discrete_parameters

    model = modal_model("coarse", 0.1, 34)
    return model, discrete_parameters(model.sim, with_internal_resonance=True)


def test_the_resonant_singlets_are_modes_30_and_33_and_the_amplitude_tunes_30_towards_3w(setting):
    model, par = setting
    entries = {e["mode"]: e for e in par["internal_resonance"]}
    assert set(entries) == {30, 33}
    w = np.sqrt(np.diag(model.k0))
    for i, e in entries.items():
        assert e["over_3omega1"] == pytest.approx(w[i] / (3 * model.sim.omega1), rel=1e-6)
        assert e["tuning"] > 0 and e["forcing"] != 0   # the chiral state stiffens and drives it
        assert abs(e["pump_own_per_delta_prime"]) > abs(e["pump_neighbour_per_delta_prime"]) > 0
    # at 2.5 nm the stiffening brings mode 30 (below 3ω1) closer and pushes 33 (above) away
    tuned = {i: np.sqrt(e["omega_ratio"] ** 2 + e["tuning"] * 2.5 ** 2) / (3 * par["omega"])
             for i, e in entries.items()}
    assert abs(tuned[30] - 1) < abs(entries[30]["over_3omega1"] - 1)
    assert abs(tuned[33] - 1) > abs(entries[33]["over_3omega1"] - 1)


def test_the_tuned_frequency_is_the_orbit_averaged_tangent(setting):
    """Ω_z,eff² = Ω_z² + tuning·r² against the mean over the δ′ = 0.1 orbit of the full
    model's tangent in mode 30's direction (every other mode's response included)."""
    from fem.steady import rotation_in_modes, steady_state

    model, par = setting
    orbit, read = steady_state(model, "chiral", apriori_chiral_start(model, par),
                               rotation_in_modes(model))
    r = float(np.mean(read.amplitude_nm))
    t = orbit.problem.t0 + np.linspace(0, orbit.problem.period, 48, endpoint=False)
    q = orbit.sample(t)[: model.n]
    k30 = np.mean([model.stretch.jacobian(qi)[30, 30] for qi in q.T]) + model.k0[30, 30]
    tangent = np.sqrt(k30) / (3 * model.sim.omega1)
    e = next(e for e in par["internal_resonance"] if e["mode"] == 30)
    apriori = np.sqrt(e["omega_ratio"] ** 2 + e["tuning"] * r ** 2) / (3 * par["omega"])
    assert apriori == pytest.approx(tangent, abs=1e-3)
    assert apriori - e["over_3omega1"] > 5e-3      # the tuning is a real effect (~1 %)


def _amplitudes(model, delta_primes):
    """Chiral steady amplitudes (nm) of a modal model along δ′, each from the last."""
    from reduction.resonance_factor import chiral_amplitudes

    return np.array(chiral_amplitudes(model, delta_primes)[0])


def test_the_apriori_extended_model_is_the_galerkin_model_on_its_four_modes(setting):
    """The singlet's effect on the δ′ = 0.1 → 0.15 amplitude ratio, by the extended discrete
    model with every parameter a priori against the modal model restricted to modes
    0, 1, 2 and 30: two independent paths from the same quartic and pump operators.

    The trimer's α is matched to the three-mode Galerkin amplitude at δ′ = 0.1 (exactly:
    the cubic trimer's amplitude scales as α^(−1/2)), so that mode 30 is tuned by the same
    amplitude in both. The sign of ``forcing`` against the pump coupling decides whether
    the two routes to 3ω add: with |forcing| the discrete factor was 0.9945 here."""
    from reduced.extended import ExtendedParams, Singlet, predict_ratio
    from reduced.model import TrimerParams

    model, par = setting
    steps = (0.1, 0.125, 0.15)
    three = _amplitudes(model.restricted([0, 1, 2]), steps)
    galerkin = _amplitudes(model.restricted([0, 1, 2, 30]), steps)[-1] / three[-1]
    r = 2.5                                        # nm: the length unit of the discrete model
    delta = 0.1 * (par["delta_per_delta_prime"] - par["neighbour_delta_per_delta_prime"])
    trimer = TrimerParams.from_omega(par["omega"], epsilon=par["epsilon"], delta=delta,
                                     alpha=par["alpha"] * r ** 2)
    alone = predict_ratio(ExtendedParams(trimer, (), 0.1), 1.5)
    trimer = trimer.with_(alpha=trimer.alpha * (alone["amplitude_old"] * r / three[0]) ** 2)
    singlet = Singlet.from_apriori(next(e for e in par["internal_resonance"] if e["mode"] == 30), r)
    discrete = (predict_ratio(ExtendedParams(trimer, (singlet,), 0.1), 1.5)["amplitude_new"]
                / predict_ratio(ExtendedParams(trimer, (), 0.1), 1.5)["amplitude_new"])
    assert galerkin < 0.99                          # the singlet costs > 1 % at δ′ = 0.15
    assert discrete == pytest.approx(galerkin, abs=2e-3)


def test_a_restricted_modal_model_is_the_model_on_those_modes(setting):
    """Dropping modes keeps the others' operators and quartic: the force of a state in the
    kept modes is the full model's force there, restricted."""
    model, _ = setting
    keep = [0, 1, 2, 30]
    sub = model.restricted(keep)
    rng = np.random.default_rng(3)
    q = np.zeros(model.n)
    q[keep] = rng.normal(size=len(keep)) * 1e-3
    assert sub.force(q[keep], 0.37) == pytest.approx(model.force(q, 0.37)[keep], rel=1e-12)
    assert sub.tangent(q[keep], 0.37) == pytest.approx(model.tangent(q, 0.37)[np.ix_(keep, keep)],
                                                      rel=1e-12)
    with pytest.raises(ValueError, match="increasing"):
        model.restricted([2, 1])


def test_the_resonant_block_and_a_plate_without_the_resonance(setting):
    """The modes that carry the resonance on `coarse`, and the factor's no-regression limit:
    a 12-mode model has no mode near 3ω1, so its factor is 1 exactly (the paper's rule)."""
    from fem.modal import ModalModel
    from reduction.resonance_factor import resonance_factor, resonant_block

    model, _ = setting
    assert resonant_block(model) == {"resonators": [0, 1, 2], "resonant": [30, 31, 32, 33],
                                     "companions": [3, 4]}
    twelve = ModalModel(model.sim, 12)
    assert resonant_block(twelve)["resonant"] == []
    assert resonance_factor(twelve, 0.1, 0.2)["factor"] == 1.0
