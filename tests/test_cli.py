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
