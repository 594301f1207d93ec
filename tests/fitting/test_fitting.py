"""Fitting the discrete model to centroid traces of a known trimer."""
import json

import numpy as np
import pytest

from fitting import TraceError, fit_traces, load_traces, predict_steady_amplitude
from fitting.predict import trimer_of
from reduced.averaging import fixed_point_amplitude as r_star
from fitting.synthetic import synthetic_traces, true_alpha_in_r_star_units
from fitting.traces import CentroidTraces, write_csv

TRUE = dict(epsilon=0.0105, delta=0.085, omega=1.0492)   # plate-like: Q = 100, δ′ ≈ 0.1


@pytest.fixture(scope="module")
def synthetic():
    traces, truth = synthetic_traces(**TRUE)
    return traces, truth, fit_traces(traces)


def _rel(value, truth):
    return value / truth - 1


def test_global_fit_recovers_parameters_within_one_percent(synthetic):
    traces, truth, res = synthetic
    a_true = true_alpha_in_r_star_units(truth, res.R_star_nm)
    g = res.trimer.values
    assert abs(_rel(g["alpha"], a_true)) < 0.01
    assert abs(_rel(g["delta"], truth["delta"])) < 0.01
    assert abs(_rel(g["epsilon"], truth["epsilon"])) < 0.01
    assert all(np.isfinite(v) for v in res.trimer.stderr.values())


def test_windowed_procedure_biases_are_as_documented(synthetic):
    """The paper's procedure comes out low (docs/fitting.md quantifies it)."""
    traces, truth, res = synthetic
    a_true = true_alpha_in_r_star_units(truth, res.R_star_nm)
    w = res.windowed
    assert -0.30 < _rel(w.epsilon, truth["epsilon"]) < -0.05
    assert -0.15 < _rel(w.alpha, a_true) < 0.0
    assert -0.10 < _rel(w.delta, truth["delta"]) < 0.0
    # the single reduced equation, fitted globally, is better but not within 1 % everywhere
    r = res.reduced.values
    errs = [abs(_rel(r["alpha"], a_true)), abs(_rel(r["delta"], truth["delta"])),
            abs(_rel(r["epsilon"], truth["epsilon"]))]
    assert max(errs) < 0.05


def test_windows_are_ordered_and_r_star_is_the_converged_mean(synthetic):
    traces, truth, res = synthetic
    w = res.windows_us
    assert w.growth[0] < w.growth[1] <= w.peak <= w.ringdown[0] < w.ringdown[1] <= w.converged[0]
    assert w.converged[1] == pytest.approx(traces.time_us[-1], abs=0.05)
    tail = np.abs(traces.w_nm[:, traces.time_us > 25]).max()
    assert res.R_star_nm == pytest.approx(tail, rel=5e-3)


def test_overlay_tracks_the_amplitude_at_late_times(synthetic):
    traces, truth, res = synthetic
    late = res.overlay_time_us > 25
    env = np.interp(res.overlay_time_us[late], res.envelope_time_us, res.envelope_nm)
    assert np.abs(res.overlay_nm[late] / env - 1).max() < 0.02


def test_prediction_rule_is_exact_for_discrete_model_inputs():
    params = {"alpha": 0.05, "delta": 0.085, "epsilon": 0.0105, "omega": 1.0492}
    out = predict_steady_amplitude(2.0, params, {"delta": 2.0})
    ratio = (r_star(trimer_of(dict(params, delta=0.17))) / r_star(trimer_of(params)))
    assert out["r_star_ratio"] == pytest.approx(ratio, rel=1e-14)
    assert out["R_star_nm"] == pytest.approx(2.0 * ratio, rel=1e-14)
    # α enters as 1/√α, ε and ω through the threshold
    assert predict_steady_amplitude(1.0, params, {"alpha": 4.0})["r_star_ratio"] == pytest.approx(0.5)


def test_prediction_from_a_fit_hits_the_new_simulation(synthetic):
    traces, truth, res = synthetic
    params = dict(res.trimer.values, omega=res.omega)
    predicted = predict_steady_amplitude(res.R_star_nm, params, {"delta": 2.0})["R_star_nm"]
    doubled, _ = synthetic_traces(**dict(TRUE, delta=2 * TRUE["delta"]))
    actual = fit_traces(doubled, global_fit=False).R_star_nm
    assert predicted == pytest.approx(actual, rel=0.01)


def test_non_chiral_start_and_noise():
    traces, truth = synthetic_traces(**TRUE, initial="single", initial_norm=2e-3, noise_nm=0.01)
    res = fit_traces(traces)
    g = res.trimer.values
    assert abs(_rel(g["delta"], truth["delta"])) < 0.02
    assert abs(_rel(g["epsilon"], truth["epsilon"])) < 0.03
    assert abs(_rel(g["alpha"], true_alpha_in_r_star_units(truth, res.R_star_nm))) < 0.03


def test_csv_from_another_program_in_other_units(tmp_path, synthetic):
    traces, _, res = synthetic
    path = tmp_path / "export.csv"
    data = np.column_stack([traces.time_us * 1e3, traces.w_nm.T * 1e3])  # ns and pm
    np.savetxt(path, data, delimiter=",", header="t_ns,a_pm,b_pm,c_pm", comments="")
    back = load_traces(path, time_unit="ns", length_unit="pm")
    assert np.allclose(back.time_us, traces.time_us) and np.allclose(back.w_nm, traces.w_nm)
    again = fit_traces(back.with_frequencies(traces.omega0_rad_per_us, traces.omega1_rad_per_us),
                       global_fit=False)
    assert again.R_star_nm == pytest.approx(res.R_star_nm, rel=1e-9)


def _traces(t, w):
    return CentroidTraces(t, w, 52.12, 54.68)


def test_bad_traces_get_clear_errors(tmp_path):
    t = np.arange(0, 30, 0.01)
    osc = np.cos(54.68 * t)
    with pytest.raises(TraceError, match="never grows"):
        fit_traces(_traces(t, np.tile(np.exp(-0.1 * t) * osc, (3, 1))))
    with pytest.raises(TraceError, match="never settles"):
        fit_traces(_traces(t, np.tile(1e-3 * np.exp(0.3 * t) * osc, (3, 1))))
    short = np.arange(0, 0.5, 0.01)
    with pytest.raises(TraceError, match="ten periods"):
        fit_traces(_traces(short, np.tile(np.cos(54.68 * short), (3, 1))))
    w = np.tile(osc, (3, 1))
    w[1, 100] = np.nan
    with pytest.raises(TraceError, match="NaN"):
        _traces(t, w)
    with pytest.raises(TraceError, match="three displacement columns"):
        _traces(t, w[:2])
    csv = tmp_path / "two.csv"
    np.savetxt(csv, np.column_stack([t, osc, osc]), delimiter=",", header="time_us,w0_nm,w1_nm",
               comments="")
    with pytest.raises(TraceError, match="three displacement columns"):
        load_traces(csv)
    with pytest.raises(TraceError, match="ω0 and ω1"):
        fit_traces(CentroidTraces(t, np.tile(osc, (3, 1))))


def test_fit_and_predict_cli(tmp_path, synthetic):
    import subprocess
    import sys
    from pathlib import Path

    traces, _, _ = synthetic
    csv = write_csv(traces, tmp_path / "run.csv")
    env = {**__import__("os").environ, "PYTHONPATH": str(Path(__file__).parents[1])}
    cmd = [sys.executable, "-m", "studies"]
    r = subprocess.run([*cmd, "fit", str(csv), "--omega0-rad-per-us", "52.12",
                        "--omega1-rad-per-us", str(52.12 * 1.0492), "-o", str(tmp_path / "fit.json"),
                        "--plot", str(tmp_path / "fit.png"), "--json"],
                       capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert set(out) >= {"alpha", "delta", "epsilon", "omega", "R_star_nm", "windows_us", "global"}
    assert set(out["windows_us"]) == {"growth", "ringdown", "converged"}
    assert set(out["global"]) >= {"alpha", "delta", "epsilon", "model"}
    assert set(out["global"]["delta"]) == {"value", "stderr"}
    assert (tmp_path / "fit.png").read_bytes()[:4] == b"\x89PNG"
    r = subprocess.run([*cmd, "predict", str(tmp_path / "fit.json"), "--delta-prime-from", "0.1",
                        "--delta-prime-to", "0.2", "--json"], capture_output=True, text=True,
                       env=env, timeout=120)
    assert r.returncode == 0, r.stderr
    pred = json.loads(r.stdout.strip().splitlines()[-1])
    assert pred["R_star_nm"] > out["R_star_nm"]
    r = subprocess.run([*cmd, "fit", str(csv)], capture_output=True, text=True, env=env)
    assert r.returncode == 2 and "Traceback" not in r.stderr and "omega0" in r.stderr
