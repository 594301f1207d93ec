"""Every discrete-model figure runs (quick settings) and its numerics sit on the theory."""
import numpy as np
import pytest

from studies.figures import FIGURES, figure_module, make_figure


@pytest.mark.parametrize("name", [n for n in FIGURES if n != "basin_radius"])
def test_figure_quick(name, tmp_path):
    path, data = make_figure(name, tmp_path / f"{name}.png", quick=True)
    assert path.read_bytes()[:4] == b"\x89PNG"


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


def test_basin_radius_quick(tmp_path):
    mod = figure_module("basin_radius")
    data = mod.compute(quick=True)
    assert np.all((data["p_basin"] >= 0) & (data["p_basin"] <= 5))
    mod.plot(data, tmp_path / "basin.png")
