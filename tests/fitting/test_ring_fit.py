"""A five-column trace (a ring of five) fits with the five-ring model: the global fit
recovers the δ and ε that made it, and FIT.json says how many resonators it had."""
import pytest

from fitting import fit_traces
from fitting.predict import fit_parameters, trimer_of
from fitting.synthetic import synthetic_traces

pytestmark = pytest.mark.slow


def test_a_five_column_trace_fits_the_five_ring():
    traces, truth = synthetic_traces(resonators=5, omega=1.142, delta=0.089, epsilon=0.0116,
                                     duration_us=40.0)
    assert traces.w_nm.shape[0] == 5
    out = fit_traces(traces, {}).to_dict()
    assert out["resonators"] == 5
    for name in ("delta", "epsilon"):
        assert out["global"][name]["value"] == pytest.approx(truth[name], rel=1e-6)
    ring = trimer_of(fit_parameters(out))
    assert ring.n == 5 and ring.phase_step == pytest.approx(truth["params"].phase_step)
