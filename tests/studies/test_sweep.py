"""Sweeps on a real dask.distributed LocalCluster (two workers, no mocks): a failing case
is recorded and the others complete, a killed worker's case is retried, a re-run computes
nothing, and the table's rows equal the standalone commands'."""
import csv
import json
import os
import warnings
from pathlib import Path

import pytest
from clihelpers import ROOT, last_json, run_cli

from sweeps import load_spec, run_sweep

pytestmark = pytest.mark.slow
TESTS = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def scheduler():
    """A LocalCluster of two single-threaded worker processes that import tests/."""
    from dask.distributed import LocalCluster

    path = os.pathsep.join([str(TESTS), str(ROOT), os.environ.get("PYTHONPATH", "")])
    warnings.filterwarnings("ignore", message=".*already in use.*")   # another cluster's port
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      env={"PYTHONPATH": path, "MKL_NUM_THREADS": "1"}) as cluster:
        yield cluster.scheduler_address


def spec_file(tmp_path, text):
    p = tmp_path / "spec.toml"
    p.write_text(text)
    return p


def test_a_failing_case_is_recorded_a_killed_worker_retried_a_rerun_computes_nothing(
        scheduler, tmp_path):
    from sweephelpers import square_case

    spec = load_spec(spec_file(tmp_path, """
kind = "square"
[grid]
x = [0, 1, 2, 3, 4, 5]
[[cases]]
x = 6
kill = true
"""))
    out = tmp_path / "out"
    res = run_sweep(spec, square_case, out, scheduler=scheduler, progress=False)
    by_x = {r["x"]: r for r in res.rows}
    assert res.failed == 1 and by_x[3]["status"] == "error"
    assert "case 3 fails on purpose" in by_x[3]["error"]
    assert all(by_x[x]["y"] == x * x for x in (0, 1, 2, 4, 5, 6))
    assert by_x[6]["attempts"] == 2          # its first worker was killed; Dask reran it
    rows = list(csv.DictReader(open(out / "table.csv")))
    assert len(rows) == 7 and rows[3]["status"] == "error"
    again = run_sweep(spec, square_case, out, scheduler=scheduler, progress=False)
    assert again.computed == 0 and again.reused == 6 and again.failed == 1   # only the error retried


def test_a_stopped_sweep_returns_at_once_with_the_rows_so_far(scheduler, tmp_path):
    """``stop`` set from another thread (the map's curves failing): the sweep does not wait
    for its running cases."""
    import threading
    import time

    from sweephelpers import sleep_case

    from sweeps import SweepSpec

    spec = SweepSpec("sleep", {"s": 4.0}, cases=[{"i": i} for i in range(4)])
    stop = threading.Event()
    threading.Timer(0.5, stop.set).start()
    t0 = time.perf_counter()
    res = run_sweep(spec, sleep_case, tmp_path / "out", scheduler=scheduler, progress=False,
                    stop=stop)
    assert time.perf_counter() - t0 < 3.0 and res.rows == [] and res.computed == 0
    assert run_sweep(spec, sleep_case, tmp_path / "out2", progress=False, stop=stop).rows == []


def test_the_table_equals_the_standalone_commands(scheduler, tmp_path):
    spec = spec_file(tmp_path, """
kind = "trimer"
batch = 3
[fixed]
epsilon = 0.01
t_end = 2000.0
[grid]
delta = [0.1, 0.2]
k = [0.5, 1.0, 1.5]
""")
    out = last_json(run_cli("sweep", spec, "-o", tmp_path / "out", "--scheduler", scheduler,
                            "--json"))
    assert out["cases"] == 6 and out["computed"] == 6 and out["failed"] == 0
    rows = list(csv.DictReader(open(tmp_path / "out" / "table.csv")))
    for r in (rows[0], rows[4]):
        one = last_json(run_cli("trimer", "trajectory", "--epsilon", "0.01", "--delta", r["delta"],
                                "--k", r["k"], "--t-end", "2000", "--json"))
        assert [float(r[f"steady_amplitude_{j}"]) for j in range(3)] == one["steady_amplitude"]
        assert r["end_state_state"] == one["end_state"]["state"]
    # the local cluster (no --scheduler) gives the same table; a re-run computes nothing
    local = last_json(run_cli("sweep", spec, "-o", tmp_path / "local", "--workers", "2", "--json"))
    assert local["computed"] == 6
    rows2 = list(csv.DictReader(open(tmp_path / "local" / "table.csv")))
    strip = lambda rs: [{k: v for k, v in r.items() if k not in ("folder", "wall_s")} for r in rs]  # noqa: E731
    assert strip(rows2) == [{**r, "status": "done"} for r in strip(rows)]
    again = last_json(run_cli("sweep", spec, "-o", tmp_path / "local", "--json"))
    assert again["computed"] == 0 and again["reused"] == 6


def test_bad_sweep_input_is_a_one_line_error(tmp_path):
    from clihelpers import assert_one_line_error

    assert_one_line_error(run_cli("sweep", tmp_path / "missing.toml"), "no sweep spec")
    bad = spec_file(tmp_path, 'kind = "trimer"\n[fixed]\nepsilon = 0.01\nbogus = 2\n')
    # the whole spec is checked before a cluster starts: nothing is left in OUT
    assert_one_line_error(run_cli("sweep", bad, "-o", tmp_path / "o", "--workers", "1"),
                          "case 0: unknown field(s) bogus")
    assert not (tmp_path / "o").exists()
    good = spec_file(tmp_path, 'kind = "trimer"\n[fixed]\nepsilon = 0.01\nt_end = 10.0\n')
    assert_one_line_error(run_cli("sweep", good, "--scheduler", "tcp://127.0.0.1:9", "-o",
                                  tmp_path / "p"), "--scheduler")
    assert not (tmp_path / "p").exists()        # no scheduler, nothing ran: no OUT left


def test_a_predictor_without_an_answer_is_null_in_the_plot_summary():
    """Past the fold the extended prediction's branch ends (NaN): the summary says null,
    so ``sweep-plot --json`` stays valid JSON (it failed with "Out of range float")."""
    import json

    import numpy as np

    from studies.sweepplots import _by_grid

    summary = _by_grid(np.array([0.1, 0.25]), np.array([2.54, np.nan]))
    assert summary == {"0.1": 2.54, "0.25": None}
    assert json.loads(json.dumps(summary, allow_nan=False)) == summary


@pytest.mark.slow
def test_a_case_naming_a_device_runs_that_device_and_its_own_fields_override_it(tmp_path):
    """``device`` in a plate case: the device file's membrane and σ0 reach the run (ω1 of a
    fresh eigen study of that plate), and a field of the case overrides the device's."""
    from fem.config import SimulationConfig
    from fem.simulation import Simulation
    from studies.sweepcases import simulate_case

    device = tmp_path / "sin-coarse.toml"
    device.write_text('name = "sin-coarse"\n[geometry]\nmesh = "coarse"\n[material]\n'
                      'preset = "sin"\n[prestress]\nsigma0_pa = 1e9\n[damping]\nq_factor = 100.0\n')
    case = {"device": str(device), "model": "modal", "modes": 6, "duration_us": 0.2,
            "delta_prime": 0.1}
    (tmp_path / "a").mkdir()
    row = simulate_case(case, tmp_path / "a")
    (tmp_path / "b").mkdir()
    halved = simulate_case({**case, "sigma0_pa": 0.5e9}, tmp_path / "b")
    for got, sigma0 in ((row, 1e9), (halved, 0.5e9)):
        cfg = SimulationConfig(mesh="coarse", material="sin", sigma0_pa=sigma0)
        assert got["omega1_rad_per_us"] == pytest.approx(Simulation(cfg).omega1, rel=1e-12)
    assert halved["omega1_rad_per_us"] < 0.75 * row["omega1_rad_per_us"]      # ω ∝ √σ0


def test_a_case_is_keyed_by_the_contents_of_the_files_it_names(tmp_path, monkeypatch):
    """Editing a device file a sweep names makes its cases new (keyed by the contents);
    a case naming no file keeps its key."""
    from sweeps.run import case_store

    monkeypatch.chdir(tmp_path)
    Path("d.toml").write_text('name = "a"\n')
    first = case_store(tmp_path, "steady", {"device": "d.toml", "delta_prime": 0.1}).key
    Path("d.toml").write_text('name = "b"\n')
    assert case_store(tmp_path, "steady", {"device": "d.toml", "delta_prime": 0.1}).key != first
    plain = {"mesh": "paper", "delta_prime": 0.1}
    from runfiles.keyed import KeyedResult
    assert case_store(tmp_path, "steady", plain).key == KeyedResult(
        tmp_path / "cases", "case", {"kind": "steady", "case": plain}).key


def test_a_second_sweep_on_an_out_in_use_is_refused_in_one_line(scheduler, tmp_path):
    """While a sweep holds OUT (its lock), another sweep on OUT exits 2 in one line and
    writes nothing there; once OUT is free the same command computes every case."""
    from clihelpers import assert_one_line_error

    from runfiles import FolderLock

    spec = spec_file(tmp_path, 'kind = "trimer"\n[fixed]\nepsilon = 0.01\nt_end = 200.0\n'
                               '[grid]\ndelta = [0.1, 0.2]\n')
    out = tmp_path / "out"
    with FolderLock(out):
        r = run_cli("sweep", spec, "-o", out, "--scheduler", scheduler, "--json")
        assert_one_line_error(r, "another sweep")
        assert sorted(p.name for p in out.iterdir()) == [".lock"]
    done = last_json(run_cli("sweep", spec, "-o", out, "--scheduler", scheduler, "--json"))
    assert done["computed"] == 2 and done["failed"] == 0
    rows = list(csv.DictReader(open(out / "table.csv")))
    assert [r["status"] for r in rows] == ["done", "done"] and not (out / ".lock").exists()


def test_every_runner_returns_only_the_results_its_plot_check_knows(tmp_path):
    """``RESULTS`` (what a [plot] may name, checked before a sweep runs) holds every key
    each kind's runner returns: a plot of a real column is never refused up front."""
    from studies.sweepcases import RESULTS, RUNNERS

    plate = {"mesh": "coarse", "modes": 12}
    cases = [("trimer", {"t_end": 300.0, "window": 50.0}),
             ("trimer-basin", {"points": 4, "t_end": 100.0}),
             ("steady", {"model": "trimer"}), ("steady", {**plate, "delta_prime": 0.1}),
             ("threshold", {**plate, "q_factor": 100}),
             ("simulate", {**plate, "model": "modal", "duration_us": 0.5, "delta_prime": 0.1})]
    for kind, case in cases:
        assert set(RUNNERS[kind](case, tmp_path)) <= set(RESULTS[kind]), kind
