"""``steady``, ``continuation`` and ``tongue`` as a user runs them (their JSON/CSV contracts)."""
import csv
import json

import numpy as np
import pytest
from clihelpers import assert_one_line_error, last_json, run_cli

from reduced.averaging import fixed_point_amplitude
from reduced.model import TrimerParams

STEADY_KEYS = {"phase_steps_rad", "floquet_multipliers_abs", "stable", "iterations", "wall_s"}


def test_steady_trimer_contract():
    out = last_json(run_cli("steady", "--model", "trimer", "--delta", "0.1", "--json"))
    assert STEADY_KEYS | {"amplitude", "period"} <= set(out)
    assert len(out["floquet_multipliers_abs"]) == 6 and out["stable"] is True
    r = fixed_point_amplitude(TrimerParams(epsilon=0.01, delta=0.1, k=1.0))
    assert np.allclose(out["amplitude"], r, rtol=1e-3)          # averaging: O(δ) away


def test_steady_modal_contract():
    out = last_json(run_cli("steady", "--model", "modal", "--mesh", "coarse", "--modes", "12",
                            "--delta-prime", "0.1", "--json"))
    assert STEADY_KEYS | {"amplitude_nm", "period_us", "sparse_solver"} <= set(out)
    assert out["period_us"] == pytest.approx(2 * 2 * np.pi / (2 * 54.7177), rel=1e-4)
    assert 2.4 < out["amplitude_nm"][0] < 2.7 and out["stable"]


@pytest.mark.slow
def test_steady_fem_contract_and_its_run_set(tmp_path):
    """The full plate by harmonic balance: the modal keys plus harmonics and residual, and
    a run set whose end state is the orbit at t = 0 (a transient continues it)."""
    from runfiles import read_run

    out = last_json(run_cli("steady", "--model", "fem", "--mesh", "coarse", "--delta-prime", "0.1",
                            "--harmonics", "1", "3", "-o", tmp_path / "s", "--json"))
    assert STEADY_KEYS | {"amplitude_nm", "period_us", "harmonics", "residual", "harmonics_nm",
                          "amplitude_nm_transient_readout", "third_harmonic",
                          "modal_amplitude_nm"} <= set(out)
    assert out["harmonics"] == [1, 3] and out["residual"] < 1e-7 and out["stable"]
    assert np.allclose(out["amplitude_nm"], out["modal_amplitude_nm"], rtol=2e-3)
    assert out["third_harmonic"]["modes"][0]["mode"] == 30          # the 1:3 singlet
    run = read_run(tmp_path / "s")
    assert run.end is not None and run.end.t_us == 0.0 and run.end.a is not None
    assert np.isclose(run.w_nm.max(), max(out["amplitude_nm"]), rtol=1e-3)


@pytest.mark.slow
def test_continuation_fem_puts_full_plate_points_on_the_modal_branch(tmp_path):
    out = last_json(run_cli("continuation", "--model", "fem", "--mesh", "coarse", "--parameter",
                            "delta-prime", "--from", "0.09", "--to", "0.11", "--points", "2",
                            "--harmonics", "1", "3", "-o", tmp_path / "b", "--json"))
    # harmonics 1, 3 only (fast): their truncation leaves the fundamental ~0.2 % off on coarse
    assert out["points"] == 2 and out["max_curve_distance"] < 4e-3 and out["failed"] == []
    assert out["stability_differs_at"] == [] and out["floquet_modes"] == 80
    assert all(r["centroid_fundamental_spread"] < 1e-6 for r in out["rows"])     # chiral
    with open(tmp_path / "b.csv") as fh:
        rows = list(csv.DictReader(fh))
    p = [float(r["parameter"]) for r in rows]          # the branch's ends: 0.09 and just past 0.11
    assert p[0] == pytest.approx(0.09, rel=1e-2) and p[1] == pytest.approx(0.111, abs=2e-3)
    assert (tmp_path / "b.png").read_bytes()[:4] == b"\x89PNG"


def test_continuation_writes_the_curve_and_its_plot(tmp_path):
    out = last_json(run_cli("continuation", "--model", "trimer", "--parameter", "delta-prime",
                            "--from", "0.02", "--to", "0.2", "--start", "0.1", "-o",
                            tmp_path / "c", "--json"))
    b = out["branches"]["chiral"]
    assert b["zero_state_at"] == pytest.approx(0.04, rel=1e-4)      # δ_th = 2ωε
    with open(tmp_path / "c.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert set(rows[0]) == {"parameter", "amplitude_0", "amplitude_1", "amplitude_2", "stable",
                            "branch", "fold", "max_multiplier_abs"}
    p = [float(r["parameter"]) for r in rows]
    assert len(rows) == b["points"] > 20 and min(p) < 0.045 and max(p) >= 0.2
    assert (tmp_path / "c.png").read_bytes()[:4] == b"\x89PNG"


def test_tongue_writes_its_table_and_figure(tmp_path):
    out = last_json(run_cli("tongue", "--model", "trimer", "--detuning", "0.99", "1.01", "5",
                            "--delta-prime", "0.02", "0.2", "4", "-o", tmp_path / "t", "--json"))
    assert out["threshold_at_resonance"] == pytest.approx(0.04, rel=1e-4)
    with open(tmp_path / "t.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 20 and {"detuning", "delta_prime", "threshold_delta_prime",
                                "discrete_threshold_delta_prime", "amplitude"} <= set(rows[0])
    assert (tmp_path / "t.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("args, needle", [
    (["steady", "--model", "modal", "--mesh", "coarse"], "--delta-prime is required"),
    (["steady", "--model", "modal", "--mesh", "coarse", "--delta-prime", "0.01"], "below the"),
    (["steady", "--model", "trimer", "--epsilon", "0.2"], "below threshold"),
    (["steady", "--model", "trimer", "--branch", "non-chiral"], "ended chiral"),
    (["continuation", "--model", "trimer", "--parameter", "delta-prime", "--from", "0.1", "--to",
      "0.1", "-o", "c"], "must differ"),
    (["continuation", "--model", "trimer", "--parameter", "delta-prime", "--from", "0.1", "--to",
      "0.2", "--start", "0.5", "-o", "c"], "lie between"),
    (["tongue", "--model", "trimer", "--detuning", "1.2", "1.1", "5", "-o", "t"], "LO < HI"),
    (["steady", "--model", "fem", "--mesh", "coarse"], "--delta-prime is required"),
    (["steady", "--model", "fem", "--delta-prime", "0.1", "--harmonics", "1", "2"], "odd"),
    (["steady", "--model", "modal", "--delta-prime", "0.1", "--harmonics", "1", "3"],
     "belong to --model fem"),
    (["continuation", "--model", "fem", "--parameter", "detuning", "--from", "0.99", "--to",
      "1.01", "-o", "c"], "delta-prime only"),
    (["continuation", "--model", "fem", "--parameter", "delta-prime", "--from", "0.1", "--to",
      "1.5", "-o", "c"], "must lie in (0, 1)"),
    (["tongue", "--model", "trimer", "--delta-prime", "0", "0.2", "2.5", "-o", "t"], "whole N"),
])
def test_bad_steady_input(args, needle, tmp_path, cli_here):
    r = cli_here(*args, cwd=tmp_path)
    assert_one_line_error(r, needle)
    assert not list(tmp_path.iterdir())


def test_curve_distance_and_folds_of_a_sampled_branch():
    from dynamics.continuation import folds
    from studies.curves import arclength, curve_distance, nearest_on_curve

    a = np.linspace(2.0, 4.0, 41)
    branch = np.c_[0.2 - 0.05 * (a - 3.0) ** 2, a]        # one fold, at δ′ = 0.2, A = 3
    assert folds(branch[:, 0], arclength(branch)) == [pytest.approx(0.2, rel=1e-6)]
    assert curve_distance((0.2, 3.0), branch) == pytest.approx(0.0, abs=1e-15)
    dist, k = nearest_on_curve((0.2 * 1.01, 3.0), branch)   # 1 % past the fold in δ′
    assert dist == pytest.approx(0.01 / 1.01, rel=1e-9) and k == 20


def test_the_threshold_at_resonance_is_read_at_one_not_at_the_nearest_row():
    """``threshold_at_resonance`` is the tongue at Γ/2ω1 = 1: the row there, else linear
    between the rows around 1 (it was the nearest row's, 0.99's on a grid without 1.0),
    else None."""
    from studies.tongues import threshold_at

    rows = [{"detuning": d, "threshold_delta_prime": t}
            for d, t in ((0.98, 0.3), (0.99, 0.2), (1.01, 0.1), (1.02, None))]
    assert threshold_at(rows) == pytest.approx(0.15)
    assert threshold_at(rows, 0.99) == 0.2
    assert threshold_at(rows, 1.015) is None and threshold_at(rows, 1.1) is None


@pytest.mark.slow
def test_both_branches_keep_the_one_found_when_the_other_cannot_start(tmp_path):
    """At δ′ 0.05–0.1 the trimer has no non-chiral state to start from: ``--branch both``
    writes the chiral branch, names the missing one with its reason and exits 1 (it
    exited 2 and threw the chiral branch away)."""
    r = run_cli("continuation", "--model", "trimer", "--parameter", "delta-prime", "--from",
                "0.05", "--to", "0.1", "--branch", "both", "-o", tmp_path / "c", "--json")
    assert r.returncode == 1, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert set(out["branches"]) == {"chiral"} and out["branches"]["chiral"]["points"] > 2
    assert "no non-chiral state" in out["missing"]["non-chiral"]
    assert "non-chiral branch not followed" in r.stderr
    rows = list(csv.DictReader(open(tmp_path / "c.csv")))
    assert rows and {row["branch"] for row in rows} == {"chiral"}


def test_a_continuation_from_below_the_threshold_starts_where_the_branch_is_born(tmp_path):
    """δ 0.01 → 0.1 with no --start: no chiral state at 0.01, so the branch is born at the
    threshold (δ = 0.04 = 2·2ε at resonance, the averaged closed form) and the CSV starts
    there with the zero state."""
    r = run_cli("continuation", "--model", "trimer", "--parameter", "delta-prime", "--from",
                "0.01", "--to", "0.1", "-o", tmp_path / "c", "--json")
    assert r.returncode == 0, r.stderr
    chiral = json.loads(r.stdout.strip().splitlines()[-1])["branches"]["chiral"]
    assert chiral["zero_state_at"] == pytest.approx(0.04, rel=1e-5)
    rows = list(csv.DictReader(open(tmp_path / "c.csv")))
    assert float(rows[0]["parameter"]) == pytest.approx(chiral["zero_state_at"], rel=1e-9)
    assert float(rows[0]["amplitude_0"]) == 0 and float(rows[-1]["parameter"]) >= 0.1


def test_an_undamped_orbit_is_marginal_not_a_verdict_of_round_off():
    """At ε = 0 the multipliers lie on the unit circle to the monodromy's accuracy
    (max |ρ| = 1 + 1e-13 here): marginal, ``stable`` null, not "unstable"."""
    out = last_json(run_cli("steady", "--model", "trimer", "--epsilon", "0", "--json"))
    assert out["stability"] == "marginal" and out["stable"] is None
    assert abs(out["floquet_multipliers_abs"][0] - 1) < 1e-8
    damped = last_json(run_cli("steady", "--model", "trimer", "--json"))
    assert damped["stability"] == "stable" and damped["stable"] is True


def test_a_steady_state_past_the_branch_fold_stops_in_one_line(cli_here):
    """The modal chiral branch on `coarse` turns back at δ′ ≈ 0.84: at δ′ = 0.95 the shooting
    Newton stagnates and the command says so, exit 2, within seconds (it ran > 90 s
    before the stagnation bound), a progress line at most before the answer."""
    import time

    t0 = time.perf_counter()
    r = cli_here("steady", "--model", "modal", "--mesh", "coarse", "--delta-prime", "0.95")
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    lines = r.stderr.strip().splitlines()
    assert "stagnated at relative residual" in lines[-1] and "no orbit near" in lines[-1]
    assert all("Newton" in line for line in lines[:-1])             # progress lines only
    assert time.perf_counter() - t0 < 60


def test_the_full_plate_branch_stops_one_point_past_its_first_fold():
    """``fem_continuation(until_fold=True)`` (benchmarks/folds_fem.py): the stop fires
    where δ′ first moves against the first step's direction, not before."""
    from types import SimpleNamespace

    from studies.fem_branch import _past_a_fold

    def orbit(p):
        return SimpleNamespace(problem=SimpleNamespace(delta_prime=p))
    stop = _past_a_fold([orbit(0.20), orbit(0.19)])          # going down in δ′
    assert stop(None, 0.15, None, 0.17) == ""
    assert stop(None, 0.1362, None, 0.1361) == "past a fold"
    up = _past_a_fold([orbit(0.10), orbit(0.11)])
    assert up(None, 0.12, None, 0.11) == "" and up(None, 0.118, None, 0.12) == "past a fold"
