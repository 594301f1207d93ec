"""Every discrete-model figure runs (quick settings) and its numerics sit on the theory."""
import numpy as np
import pytest

from studies.figures import FIGURES, figure_module, make_figure


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in FIGURES if n != "basin_radius"])
def test_figure_quick_draws_a_png(name, tmp_path):
    """Each figure draws (its numbers are checked by the tests below)."""
    path, data = make_figure(name, tmp_path / f"{name}.png", quick=True)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 20_000


def test_fourpanel_numerics_on_theory():
    data = figure_module("4panel").compute(quick=True, t_end=10000.0)  # the paper's length
    for name in ("epsilon", "delta", "k"):
        d = data[name]
        ok = d["r_star"] > 0.15   # away from the threshold, where convergence is slow
        rel = np.abs(d["amplitude"][ok].mean(axis=1) / d["r_star"][ok] - 1)
        assert rel.max() < 0.01, name


def test_reducedplot_collapses():
    data = figure_module("reducedplot").compute(quick=True)
    for s in data["sets"]:
        ok = s["w_rs"] < 0.9   # near threshold g → 0 and t = 2000 is too short to converge
        theory = np.sqrt(2 / 3) * (1 - s["w_rs"][ok] ** 2) ** 0.25
        assert np.abs(s["r_rs"][ok] / theory - 1).max() < 0.03, s["label"]


def test_periods_on_quadrature_curve():
    data = figure_module("integralandextracted").compute(quick=True)
    for s in data["sets"]:
        if s["delta"] == 0.1:   # small δ: averaging is accurate
            assert np.nanmax(np.abs(s["T_extracted"] / s["T_predicted"] - 1)) < 0.03


@pytest.mark.slow
def test_basin_radius_quick(tmp_path):
    """The paper's finding: the basin grows with the coupling k; and each result lies
    between the largest radius that converged and the smallest that did not."""
    mod = figure_module("basin_radius")
    data = mod.compute(quick=True)
    assert np.all(np.diff(data["p_basin"]) > 0)
    for p_basin, history in zip(data["p_basin"], data["history"]):
        ok = [p for p, f in history if f == 0]
        bad = [p for p, f in history if f == 1]
        assert max(ok, default=0.0) <= p_basin + 1e-12 and p_basin <= min(bad, default=5.0) + 0.01
    mod.plot(data, tmp_path / "basin.png")


def test_baselinespectra_amplify_exactly_inside_the_predicted_region():
    data = figure_module("baselinespectra").compute(quick=True)
    inside = {"epsilon": lambda v, b: v < b[0], "delta": lambda v, b: v > b[0],
              "k": lambda v, b: v < b[0], "gamma": lambda v, b: b[0] < v < b[1]}
    for name, d in data.items():
        amplified = d["abs_rho"][:, 0] > 1
        predicted = np.array([inside[name](v, d["threshold"]) for v in d["values"]])
        assert np.array_equal(amplified, predicted), name
        assert predicted.any() and (name == "k" or not predicted.all())


def test_threepanel_settles_on_the_chiral_fixed_point():
    data = figure_module("threepanel").compute(quick=True)
    assert np.allclose(data["steady_amplitude"], data["r_star"], rtol=5e-3)
    assert np.allclose(data["phase_steps"], -2 * np.pi / 3, atol=2e-3)
    assert 0 < data["t_nl"] < data["t"][-1]


def test_conservedqty_start_on_the_fixed_point_stays_there():
    data = figure_module("conservedqty").compute(quick=True)
    i = int(np.argmin(np.abs(data["r0"] - data["r_star"])))
    assert np.abs(data["x"][i]).max() == pytest.approx(data["r_star"], rel=0.03)
    assert np.allclose(data["reduced"][i], data["r_star"], rtol=1e-6)
    # every other start oscillates in amplitude (it is not a fixed point)
    others = [j for j in range(len(data["r0"])) if j != i]
    assert all(np.ptp(data["reduced"][j]) > 0.1 * data["r0"][j] for j in others)


def test_chirality_sweeps_end_chiral_inside_the_amplification_window():
    from reduced.averaging import gamma_window
    from studies.figures.chirality import BASE
    data = figure_module("chirality").compute(quick=True)
    for name in ("k", "epsilon", "delta", "norm"):
        assert np.all(data[name]["delta_phi_max"] < 1e-3), name
    lo, hi = gamma_window(BASE)
    g = data["gamma"]
    inside = (g["values"] > lo) & (g["values"] < hi)
    assert inside.any() and np.all(g["delta_phi_max"][inside] < 1e-3)
    assert np.all(data["random"]["delta_phi_max"] < 1e-3)


def test_responselimit_branches_start_at_the_window_edges():
    data = figure_module("responselimit").compute(quick=True)
    g, (lo, hi) = data["gamma"], data["window"]
    for c in data["curves"]:
        assert np.array_equal(np.isfinite(c["stable"]), g >= lo)
        assert np.array_equal(np.isfinite(c["unstable"]), g >= hi)
    amplified = data["abs_rho"].max(axis=1) > 1
    gf = data["gamma_floquet"]
    assert np.array_equal(amplified, (gf > lo) & (gf < hi))


def test_piover3_perturbation_theory_holds_at_small_k_and_errs_at_second_order():
    data = figure_module("piover3").compute(quick=True)
    k, err = data["k"], np.abs(data["pert_r"] / data["amp"] - 1).max(axis=1)
    assert np.all(err[k <= 0.01] < 0.01)
    assert err[k == 0.02][0] > 3 * err[k == 0.01][0]
