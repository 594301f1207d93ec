import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

CLI = [sys.executable, "-m", "studies"]
ENV = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1])}


def run(*args, cwd=None):
    return subprocess.run([*CLI, *args], capture_output=True, text=True, timeout=600, env=ENV,
                          cwd=cwd)


@pytest.mark.parametrize("sub", [[], ["mesh"], ["modes"]])
def test_help_everywhere(sub):
    r = run(*sub, "--help")
    assert r.returncode == 0 and "usage" in r.stdout


def test_modes_json_contract():
    r = run("modes", "--mesh", "coarse", "--n", "4", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert len(out["omega_rad_per_us"]) == 4 and len(out["f_MHz"]) == 4
    assert out["omega_rad_per_us"] == sorted(out["omega_rad_per_us"])
    assert set(out["mesh"]) >= {"triangles", "dofs"} and out["mesh"]["triangles"] > 0
    assert out["degenerate_split"] < 1e-9 and out["wall_s"] > 0


@pytest.mark.parametrize("args, needle", [
    (["modes", "--mesh", "no-such-mesh.vtu"], "neither a preset"),
    (["modes", "--mesh", "coarse", "--n", "2"], "at least 3"),
    (["mesh", "--hole-side-um", "9", "-o", "x.vtu"], "not strictly inside"),
    (["mesh", "--h-bulk-um", "-1", "-o", "x.vtu"], "must be positive"),
    (["mesh"], "-o PATH"),
    (["modes", "--n", "many"], "invalid int"),
])
def test_bad_input_is_one_line_exit_2(args, needle, tmp_path):
    r = run(*args, cwd=tmp_path)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert needle in r.stderr


def test_mesh_command_writes_custom_mesh(tmp_path):
    out = tmp_path / "small.vtu"
    r = run("mesh", "--preset", "coarse", "--side-um", "12", "--h-bulk-um", "0.8", "-o", str(out), "--json")
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout.strip().splitlines()[-1])
    assert info["files"] == [str(out)] and out.exists() and out.with_suffix(".json").exists()
    r = run("modes", "--mesh", str(out), "--n", "3", "--json")
    assert r.returncode == 0, r.stderr
    w0 = json.loads(r.stdout.strip().splitlines()[-1])["omega_rad_per_us"][0]
    assert w0 > 60  # a smaller plate rings higher (≈ 52 rad/µs at 16.5 µm)


def _last_json(r):
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_trimer_fixed_point_contract():
    out = _last_json(run("trimer", "fixed-point", "--epsilon", "0.01", "--delta", "0.1", "--k", "1",
                         "--json"))
    assert set(out) >= {"r_star", "c_star", "gamma_min", "growth_rate", "omega_rd"}
    assert abs(out["gamma_min"] - 3.97708) < 1e-5


def test_trimer_trajectory_contract():
    out = _last_json(run("trimer", "trajectory", "--epsilon", "0.01", "--delta", "0.1", "--k", "1",
                         "--t-end", "10000", "--initial", "floquet", "--json"))
    assert len(out["steady_amplitude"]) == 3
    assert all(abs(a / out["r_star"] - 1) < 5e-3 for a in out["steady_amplitude"])
    assert out["delta_phi_max"] < 1e-3


def test_trimer_other_subcommands(tmp_path):
    out = _last_json(run("trimer", "floquet", "--json"))
    assert abs(out["growth_rate_floquet"] / out["growth_rate_averaging"] - 1) < 1e-3
    out = _last_json(run("trimer", "period", "--epsilon", "0", "--delta", "0.6", "--r0", "0.4",
                         "--json"))
    assert out["orbit"] == "closed" and abs(out["T_elliptic"] / out["T_quadrature"] - 1) < 1e-9
    out = _last_json(run("trimer", "sweep", "--param", "delta", "--values", "0.1", "0.2",
                         "--t-end", "3000", "--json"))
    assert len(out["steady_amplitude"]) == 2 and len(out["r_star"]) == 2
    out = _last_json(run("trimer", "basin", "--epsilon", "0.06", "--delta", "0.6", "--points", "4",
                         "--t-end", "300", "--json"))
    assert 0 <= out["p_basin"] <= 5 and len(out["evaluations"]) == 8


@pytest.mark.parametrize("args, needle", [
    (["trimer", "fixed-point", "--epsilon", "-1"], "non-negative"),
    (["trimer", "trajectory", "--t-end", "-5"], "positive"),
    (["trimer", "period", "--r0", "0.3"], "undamped"),
    (["trimer", "basin", "--epsilon", "0.2"], "below threshold"),
    (["trimer", "sweep", "--param", "k"], "--values"),
    (["figures", "nosuch"], "unknown figure"),
])
def test_trimer_bad_input(args, needle, tmp_path):
    r = run(*args, cwd=tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr and needle in r.stderr


def test_installed_package_is_complete(tmp_path):
    """From outside the source tree (no PYTHONPATH): every subpackage and the presets ship."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    code = ("import dynamics.integrators, runfiles, studies.commands, studies.figures, fem.modal, reduced.ensemble, fitting.fit;"
            "from meshes import load_mesh; print(load_mesh('coarse').n_triangles)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path,
                       env=env, timeout=120)
    assert r.returncode == 0, r.stderr
    assert int(r.stdout.strip()) > 0
