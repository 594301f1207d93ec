"""``chiral-plates reproduce --quick``: the paper's workflow end to end on ``coarse`` (real
modal runs), its stage cache, and report.json against the standalone commands."""
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from clihelpers import last_json, run_cli

pytestmark = pytest.mark.slow

CONTRACT = {"omega_rad_per_us", "R_star_nm", "end_state", "fit", "predicted_R_star_nm_0.2",
            "prediction_error_rel", "paper", "model", "mesh", "wall_s", "sparse_solver"}
RUN_KEYS = {"0.1/mode1", "0.2/mode1", "0.2/ccw"}


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    """One quick reproduce into a folder, its JSON and its stderr."""
    out = tmp_path_factory.mktemp("report")
    r = run_cli("reproduce", "--quick", "-o", out, "--json")
    return out, last_json(r), r.stderr


def test_report_has_every_contract_key_and_the_paper_states(quick):
    out, payload, _ = quick
    report = json.loads((out / "report.json").read_text())
    assert CONTRACT <= set(report) and CONTRACT <= set(payload)
    assert set(report["R_star_nm"]) == set(report["end_state"]) == RUN_KEYS
    assert {"alpha", "delta", "epsilon", "omega", "global"} <= set(report["fit"])
    assert {"paper_rule", "extended", "modal"} <= set(report["predicted_R_star_nm_0.2"])
    errors = report["prediction_error_rel"]       # the extended model beats the paper's rule
    assert abs(errors["extended"]) < abs(errors["paper_rule"])
    assert set(report["prediction_error_rel"]) == set(report["predicted_R_star_nm_0.2"])
    assert report["end_state"]["0.1/mode1"] == "chiral"
    assert report["end_state"]["0.2/ccw"] == "chiral"
    assert report["model"] == "modal" and report["mesh"] == "coarse"
    # the modal steady state predicts the modal run's own amplitude (ringing ~1e-4)
    assert abs(report["prediction_error_rel"]["modal"]) < 1e-3
    for name in ("comsol_ab", "comsol_c", "comsol_d"):
        assert (out / f"{name}.png").read_bytes()[:4] == b"\x89PNG"
    md = (out / "report.md").read_text()
    assert "| ε, windowed | 0.01318 |" in md and "comsol_d.png" in md and " ± " in md


@pytest.fixture(scope="module")
def standalone(quick, tmp_path_factory):
    """``fit --model extended`` of the quick report's δ′ = 0.1 run and ``predict`` of
    δ′ = 0.2 from it, as a user runs them: their folder, the fit and the prediction."""
    _, report, _ = quick
    out = tmp_path_factory.mktemp("standalone")
    fit = last_json(run_cli("fit", report["files"]["runs"]["0.1/mode1"], "--model", "extended",
                            "-o", out / "fit.json", "--json"))
    pred = last_json(run_cli("predict", out / "fit.json", "--delta-prime-to", "0.2", "--json"))
    return out, fit, pred


@pytest.fixture(scope="module")
def changed(quick):
    """The quick report with δ′ = 0.15 for the predicted runs, into the same folder: the
    report and what it said it computed."""
    from studies.report import assemble
    from studies.reproduce import Settings, reproduce

    out, _, _ = quick
    said = []
    s = replace(Settings.quick(), delta_prime_to=0.15)
    return assemble(s, reproduce(s, out, progress=said.append)), said


def test_report_equals_the_standalone_commands(quick, standalone, changed, tmp_path):
    """The report's runs and fits are what ``simulate``, ``fit`` and ``predict`` give (the
    standalone run is the changed report's δ′ = 0.15 ccw run: one run fewer)."""
    _, report, _ = quick
    _, fit, pred = standalone
    r = last_json(run_cli("simulate", "--model", "modal", "--mesh", "coarse", "--delta-prime",
                          "0.15", "--initial", "ccw", "--duration-us", "30", "-o",
                          tmp_path / "ccw", "--quiet", "--json"))
    ran = changed[0]
    assert np.mean(r["steady_amplitude_nm"]) == pytest.approx(ran["R_star_nm"]["0.15/ccw"], rel=1e-12)
    assert r["end_state"]["state"] == ran["end_state"]["0.15/ccw"]
    for k in ("alpha", "delta", "epsilon", "omega"):
        assert fit[k] == pytest.approx(report["fit"][k], rel=1e-12)
    own = json.loads(Path(report["files"]["fit"]).read_text())     # reproduce's fit.json
    for which in ("global", "global_extended"):
        for k in ("alpha", "delta", "epsilon"):
            assert fit[which][k]["value"] == pytest.approx(own[which][k]["value"],
                                                           rel=1e-12), (which, k)
    assert pred["R_star_nm_paper_rule"] == pytest.approx(
        report["predicted_R_star_nm_0.2"]["paper_rule"], rel=1e-12)
    assert pred["R_star_nm"] == pytest.approx(report["predicted_R_star_nm_0.2"]["extended"],
                                              rel=1e-9)


def test_a_second_run_computes_nothing(quick):
    out, first, _ = quick
    r = run_cli("reproduce", "--quick", "-o", out, "--json")
    again = last_json(r)
    assert "[reproduce]" not in r.stderr, r.stderr
    assert again["R_star_nm"] == first["R_star_nm"] and again["fit"] == first["fit"]
    assert again["wall_s"] < 5


def test_a_changed_delta_prime_recomputes_only_what_depends_on_it(quick, changed):
    _, first, _ = quick
    report, said = changed
    assert said[0] == "run 0.15/mode1 (modal)" and said[1] == "run 0.15/ccw (modal)", said
    assert not any(m.startswith(("eigen", "fit", "run 0.1/")) for m in said), said
    assert report["R_star_nm"]["0.1/mode1"] == first["R_star_nm"]["0.1/mode1"]
    assert report["fit"] == first["fit"]
    # a smaller δ′ gives a smaller chiral amplitude
    assert report["R_star_nm"]["0.15/ccw"] < first["R_star_nm"]["0.2/ccw"]


def test_the_extended_prediction_is_within_0p2_percent(quick, standalone):
    """``fit --model extended`` and ``predict`` on the quick report's δ′ = 0.1 run: within
    0.2 % of the modal model's own δ′ = 0.2 steady state, where the paper's rule is 2.5 %
    off (docs/modal.md: +0.01 % on coarse, −0.02 % on paper)."""
    _, report, _ = quick
    folder, fit, pred = standalone
    assert fit["model"] == "extended"
    assert [e["mode"] for e in fit["extended"]["internal_resonance"]] == [30, 33]
    assert pred["model"] == "extended" and pred["stable"]
    truth = report["predicted_R_star_nm_0.2"]["modal"]
    assert abs(pred["R_star_nm"] / truth - 1) < 2e-3
    assert abs(pred["R_star_nm_paper_rule"] / truth - 1) > 2e-2
    assert pred["resonance"]["modes"] == {"resonators": [0, 1, 2], "resonant": [30, 31, 32, 33],
                                          "companions": [3, 4]}
    # the trimer and its singlets alone carry the four-mode resonance, stronger than the plate's
    assert pred["R_star_nm_singlets"] < pred["R_star_nm"]
    # past the loop's fold the branch the factor follows has ended: the paper's rule still
    # answers, and the extended prediction is named missing with its reason
    past = run_cli("predict", folder / "fit.json", "--delta-prime-to", "0.25", "--json")
    assert past.returncode == 0, past.stderr
    answer = last_json(past)
    assert answer["model"] == "trimer" and "ends before" in answer["missing"]["extended"]
    assert answer["R_star_nm"] == answer["R_star_nm_paper_rule"]
    # --use windowed asks for the windowed rule: that answers, under its own label
    windowed = last_json(run_cli("predict", folder / "fit.json", "--delta-prime-to", "0.2",
                                 "--use", "windowed", "--json"))
    assert windowed["model"] == "trimer" and "global fit" in windowed["missing"]["extended"]
    assert windowed["R_star_nm"] == pytest.approx(
        report["predicted_R_star_nm_0.2"]["paper_rule_windowed"], rel=1e-12)
