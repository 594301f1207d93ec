"""``fit --model extended`` and ``predict`` end to end on a coarse modal run: the extended
prediction of the δ′ = 0.2 chiral amplitude lies closer to the modal model's own steady
state than the paper's rule (docs/modal.md: +0.9 % against +2.0 % on paper, +1.2 % against +2.5 % here)."""
import numpy as np
import pytest
from clihelpers import last_json, run_cli

pytestmark = pytest.mark.slow


def test_the_extended_prediction_beats_the_paper_rule(tmp_path):
    run = tmp_path / "m01"
    last_json(run_cli("simulate", "--model", "modal", "--mesh", "coarse", "--delta-prime", "0.1",
                      "--duration-us", "30", "-o", run, "--quiet", "--json"))
    fit = last_json(run_cli("fit", run, "--model", "extended", "-o", tmp_path / "fit.json",
                            "--json"))
    assert fit["model"] == "extended"
    assert [e["mode"] for e in fit["extended"]["internal_resonance"]] == [30, 33]
    pred = last_json(run_cli("predict", tmp_path / "fit.json", "--delta-prime-to", "0.2", "--json"))
    assert pred["model"] == "extended" and pred["stable"]
    steady = last_json(run_cli("steady", "--model", "modal", "--mesh", "coarse", "--delta-prime",
                               "0.2", "--json"))
    truth = np.mean(steady["amplitude_nm"])
    assert abs(pred["R_star_nm"] / truth - 1) < abs(pred["R_star_nm_paper_rule"] / truth - 1)
    assert abs(pred["R_star_nm"] / truth - 1) < 0.6 * abs(pred["R_star_nm_paper_rule"] / truth - 1)
