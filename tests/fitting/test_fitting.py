"""Fitting the discrete model to centroid traces of a known trimer."""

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


@pytest.mark.slow
def test_standard_errors_are_honest_and_scale_with_the_noise():
    """Over noise seeds the fitted values scatter by their standard errors (|z| < 3), and
    the errors grow in proportion to the noise (4× the noise: 3.5–4.5× the error)."""
    sigma = {}
    for noise in (0.0025, 0.01):
        for seed in range(2):
            traces, truth = synthetic_traces(**TRUE, noise_nm=noise, seed=seed, initial_norm=1e-2)
            res = fit_traces(traces)
            g, e = res.trimer.values, res.trimer.stderr
            true = {"alpha": true_alpha_in_r_star_units(truth, res.R_star_nm),
                    "delta": truth["delta"], "epsilon": truth["epsilon"]}
            for k in true:
                assert abs(g[k] - true[k]) < 3 * e[k], (noise, seed, k)
                sigma.setdefault(k, {}).setdefault(noise, []).append(e[k])
    for k, by_noise in sigma.items():
        assert 3.5 < np.mean(by_noise[0.01]) / np.mean(by_noise[0.0025]) < 4.5, k


def test_windowed_procedure_biases_are_as_documented(synthetic):
    """The paper's procedure comes out low, by the amounts docs/fitting.md tabulates
    (plate-like, Floquet start: α −4.83 %, δ −4.74 %, ε −18.05 %), and the single reduced
    equation fitted globally by −1.05 %, −1.53 %, +0.62 %."""
    traces, truth, res = synthetic
    a_true = true_alpha_in_r_star_units(truth, res.R_star_nm)
    w, r = res.windowed, res.reduced.values
    for got, want in ((_rel(w.alpha, a_true), -0.0483), (_rel(w.delta, truth["delta"]), -0.0474),
                      (_rel(w.epsilon, truth["epsilon"]), -0.1805),
                      (_rel(r["alpha"], a_true), -0.0105), (_rel(r["delta"], truth["delta"]), -0.0153),
                      (_rel(r["epsilon"], truth["epsilon"]), 0.0062)):
        assert got == pytest.approx(want, abs=0.001)


def test_windows_are_ordered_and_r_star_is_the_converged_mean(synthetic):
    traces, truth, res = synthetic
    w = res.windows_us
    assert w.growth[0] < w.growth[1] <= w.peak <= w.ringdown[0] < w.ringdown[1] <= w.converged[0]
    assert w.converged[1] == pytest.approx(traces.time_us[-1], abs=0.1)   # the last peak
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


def test_fit_reads_frequencies_and_config_from_the_run_file(synthetic, tmp_path):
    from runfiles import RunPaths, RunRecord, write_run
    traces, _, _ = synthetic
    meta = {"omega0_rad_per_us": traces.omega0_rad_per_us,
            "omega1_rad_per_us": traces.omega1_rad_per_us, "config": {"delta_prime": 0.1}}
    write_run(RunPaths.from_prefix(tmp_path / "runs" / "dp0.1"),
              RunRecord(traces.time_us, traces.w_nm, meta))
    back = load_traces(tmp_path / "runs" / "dp0.1")          # the prefix simulate -o wrote
    assert back.omega == pytest.approx(traces.omega, rel=1e-15) and back.config["delta_prime"] == 0.1
    assert back.with_frequencies(52.0, None).omega == pytest.approx(traces.omega1_rad_per_us / 52.0)


def test_window_overrides_are_used(synthetic):
    traces, truth, res = synthetic
    again = fit_traces(traces, {"growth": (6.0, 8.0), "converged": (25.0, 29.9)}, global_fit=False)
    assert again.windows_us.growth == (6.0, 8.0) and again.windows_us.converged == (25.0, 29.9)
    assert again.windowed.delta != res.windowed.delta
    assert again.R_star_nm == pytest.approx(res.R_star_nm, rel=2e-3)


def test_prediction_from_a_fit_hits_the_new_simulation(synthetic):
    traces, truth, res = synthetic
    params = dict(res.trimer.values, omega=res.omega)
    predicted = predict_steady_amplitude(res.R_star_nm, params, {"delta": 2.0})["R_star_nm"]
    doubled, _ = synthetic_traces(**dict(TRUE, delta=2 * TRUE["delta"]))
    actual = fit_traces(doubled, global_fit=False).R_star_nm
    assert predicted == pytest.approx(actual, rel=0.01)


@pytest.mark.slow
def test_non_chiral_start_and_noise():
    traces, truth = synthetic_traces(**TRUE, initial="single", initial_norm=2e-3, noise_nm=0.01)
    res = fit_traces(traces)
    g = res.trimer.values
    assert abs(_rel(g["delta"], truth["delta"])) < 0.02
    assert abs(_rel(g["epsilon"], truth["epsilon"])) < 0.03
    assert abs(_rel(g["alpha"], true_alpha_in_r_star_units(truth, res.R_star_nm))) < 0.03


def test_csv_from_another_program_in_other_units(tmp_path, synthetic):
    """Columns by name in any order, units from the header, comment lines skipped."""
    traces, _, res = synthetic
    path = tmp_path / "export.csv"
    data = np.column_stack([traces.w_nm[2] * 1e3, traces.time_us * 1e3, traces.w_nm[0] * 1e3,
                            traces.w_nm[1] * 1e3])                       # ns and pm
    np.savetxt(path, data, delimiter=",", header="# exported by another program\n"
               "w2_pm,time_ns,w0_pm,w1_pm", comments="")
    back = load_traces(path)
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
    with pytest.raises(TraceError, match="need displacement columns w0, w1, w2"):
        load_traces(csv)
    with pytest.raises(TraceError, match="ω0 and ω1"):
        fit_traces(CentroidTraces(t, np.tile(osc, (3, 1))))


@pytest.mark.slow
def test_fit_and_predict_cli(tmp_path, synthetic):
    from clihelpers import assert_one_line_error, last_json, run_cli

    traces, _, _ = synthetic
    csv = write_csv(traces, tmp_path / "run.csv")
    out = last_json(run_cli("fit", csv, "--omega0-rad-per-us", "52.12", "--omega1-rad-per-us",
                            52.12 * 1.0492, "-o", tmp_path / "fit.json", "--plot",
                            tmp_path / "fit.png", "--json"))
    assert set(out) >= {"alpha", "delta", "epsilon", "omega", "R_star_nm", "windows_us", "global"}
    assert set(out["windows_us"]) == {"growth", "ringdown", "converged"}
    assert set(out["global"]) >= {"alpha", "delta", "epsilon", "model"}
    assert set(out["global"]["delta"]) == {"value", "stderr"}
    assert (tmp_path / "fit.png").read_bytes()[:4] == b"\x89PNG"
    for use, params in (("global", {k: out["global"][k]["value"] for k in ("alpha", "delta",
                                                                           "epsilon")}),
                        ("windowed", {k: out[k] for k in ("alpha", "delta", "epsilon")})):
        pred = last_json(run_cli("predict", tmp_path / "fit.json", "--delta-prime-from", "0.1",
                                 "--delta-prime-to", "0.2", "--use", use, "--json"))
        params["omega"] = out["omega"]
        rule = out["R_star_nm"] * (r_star(trimer_of(dict(params, delta=2 * params["delta"])))
                                   / r_star(trimer_of(params)))
        assert pred["R_star_nm"] == pytest.approx(rule, rel=1e-12) and pred["fit_used"] == use
        assert pred["model"] == "trimer" and pred["R_star_nm_paper_rule"] == pred["R_star_nm"]
    # a CSV fit does not know its run's δ′: predict asks for it
    assert_one_line_error(run_cli("predict", tmp_path / "fit.json", "--delta-prime-to", "0.2"),
                          "--delta-prime-from")
    assert_one_line_error(run_cli("fit", csv), "omega0")


@pytest.mark.slow
def test_the_global_fit_does_not_depend_on_the_traces_last_digits():
    """Traces that differ in their last digits (a run on another thread count) fit to the
    same parameters, far inside the stated errors: the fit stops at its optimum, not where
    the integrator's step choices or a peak moving past a sample stall it (at the paper's
    rtol 1e-6, with peaks read on a grid, α moved by ~1σ)."""
    traces, _ = synthetic_traces(**TRUE, noise_nm=0.003, seed=3, initial_norm=1e-2)
    wiggle = 1 + 1e-11 * np.random.default_rng(4).standard_normal(traces.w_nm.shape)
    other = CentroidTraces(traces.time_us, traces.w_nm * wiggle, traces.omega0_rad_per_us,
                           traces.omega1_rad_per_us, "synthetic, last digits changed")
    a, b = (fit_traces(t).trimer for t in (traces, other))
    # where the fit stops (STEADY_DIGITS) leaves 0.8-1.3e-4 σ between the two on an AMD
    # EPYC host (wiggles of seeds 4, 5, 6), under 1e-4 σ on earlier hosts: 1e-3 σ is
    # that stopping rule's reach, a thousandth of the failure this guards
    for k in ("alpha", "delta", "epsilon"):
        assert abs(a.values[k] - b.values[k]) < 1e-3 * a.stderr[k], k
