"""``fit`` fits the discrete model only to a run in the state it describes: a settled
chiral state; anything else is refused, or fitted with ``--allow-non-chiral`` and recorded."""
import json

import pytest

from fitting.synthetic import synthetic_traces
from fitting.traces import CentroidTraces, write_csv

FREQ = ["--omega0-rad-per-us", "52.12", "--omega1-rad-per-us", str(52.12 * 1.0492)]


@pytest.fixture(scope="module")
def traces():
    return synthetic_traces(epsilon=0.0105, delta=0.085, omega=1.0492)[0]


def test_a_chiral_run_is_fitted_and_says_so(traces, tmp_path, cli_here):
    csv = write_csv(traces, tmp_path / "run.csv")
    r = cli_here("fit", csv, *FREQ, "--no-global", "-o", tmp_path / "fit.json")
    assert r.returncode == 0, r.stderr
    state = json.loads((tmp_path / "fit.json").read_text())["run_state"]
    assert state["state"] == "chiral" and state["allowed_by"] is None
    assert state["direction"] == "ccw" and state["delta_phi_max_rad"] < 0.02


def test_a_non_chiral_run_is_refused_or_fitted_on_request(traces, tmp_path, cli_here):
    w = traces.w_nm.copy()
    w[1] *= 1.15                                   # one resonator 15 % larger: not chiral
    other = CentroidTraces(traces.time_us, w, traces.omega0_rad_per_us,
                           traces.omega1_rad_per_us, "one resonator scaled")
    csv = write_csv(other, tmp_path / "run.csv")
    r = cli_here("fit", csv, *FREQ, "--no-global", "-o", tmp_path / "fit.json")
    assert r.returncode == 2 and "ends non-chiral" in r.stderr and "--allow-non-chiral" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and not (tmp_path / "fit.json").exists()
    r = cli_here("fit", csv, *FREQ, "--no-global", "--allow-non-chiral", "-o", tmp_path / "fit.json")
    assert r.returncode == 0 and "fitted with --allow-non-chiral" in r.stdout
    state = json.loads((tmp_path / "fit.json").read_text())["run_state"]
    assert state["state"] == "non-chiral" and state["allowed_by"] == "--allow-non-chiral"
    r = cli_here("predict", tmp_path / "fit.json", "--delta-prime-from", "0.1",
                 "--delta-prime-to", "0.2", "--use", "windowed", "--json")
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert r.returncode == 0 and out["run_state"]["state"] == "non-chiral"
