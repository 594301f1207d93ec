"""The extended model's global fit (fitting/global_fit.py ``fit_extended``) and its
prediction, on traces the extended model itself made (fitting/synthetic.py): the truth
is known, so the fit must recover it and the prediction must reproduce the model's own
δ′ = 0.2 run."""
import pytest

from fitting import fit_traces
from fitting.predict import predict_extended
from fitting.synthetic import synthetic_traces, true_alpha_in_r_star_units

# the paper plate's mode 30 (modal-parameters --json, key internal_resonance, `paper`)
MODE30 = {"omega_ratio": 3.0515, "epsilon": 0.0105, "forcing": -2.713e-4, "tuning": 0.03293,
          "centroid_weight": 0.2205, "pump_own_per_delta_prime": 0.02602,
          "pump_neighbour_per_delta_prime": -0.01377}
TRUE = dict(epsilon=0.0105, delta=0.0915, omega=1.0492, alpha=1.0, length_nm=10.0,
            initial_norm=5e-4)

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def fitted():
    traces, truth = synthetic_traces(**TRUE, internal_resonance=[MODE30], delta_prime=0.1)
    return fit_traces(traces, internal_resonance=[MODE30], delta_prime=0.1), truth


def test_the_extended_fit_recovers_the_model_that_made_the_traces(fitted):
    fit, truth = fitted
    got = fit.extended.values
    assert got["alpha"] == pytest.approx(true_alpha_in_r_star_units(truth, fit.R_star_nm),
                                         rel=1e-3)
    assert got["delta"] == pytest.approx(TRUE["delta"], rel=1e-3)
    assert got["epsilon"] == pytest.approx(TRUE["epsilon"], rel=1e-3)
    # the trimer's fit reads the singlet's 3ω content at the centroids as its own cubic
    assert fit.trimer.values["alpha"] != pytest.approx(got["alpha"], rel=2e-3)
    assert "global_extended" in fit.to_dict()


def test_the_prediction_is_the_models_own_doubled_run(fitted):
    fit, _ = fitted
    g = fit.extended.values
    params = {"alpha": g["alpha"], "delta": g["delta"], "epsilon": g["epsilon"], "omega": fit.omega}
    predicted = predict_extended(fit.R_star_nm, params, [MODE30], 0.1, 2.0)
    doubled, _ = synthetic_traces(**dict(TRUE, delta=2 * TRUE["delta"], duration_us=40.0),
                                  internal_resonance=[MODE30], delta_prime=0.2)
    simulated = fit_traces(doubled, global_fit=False).R_star_nm
    assert predicted["stable"]
    assert predicted["R_star_nm_orbit"] == pytest.approx(simulated, rel=1e-3)
