"""The command line of the package under test, as real processes."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest
from clihelpers import assert_one_line_error, last_json
from clihelpers import run_cli as run


@pytest.mark.parametrize("sub", [[], ["mesh"], ["modes"], ["simulate"], ["modal-parameters"],
                                 ["trimer"], ["trimer", "basin"], ["fit"], ["predict"], ["figures"]])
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
    (["modes", "--mesh", "coarse", "--n", "2"], "must be ≥ 3"),
    (["mesh", "--hole-side-um", "9", "-o", "x.vtu"], "not strictly inside"),
    (["mesh", "--h-bulk-um", "-1", "-o", "x.vtu"], "must be > 0"),
    (["mesh"], "-o PATH"),
    (["modes", "--n", "many"], "expected an integer"),
])
def test_bad_input_is_one_line_exit_2(args, needle, tmp_path):
    r = run(*args, cwd=tmp_path)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert needle in r.stderr


@pytest.mark.slow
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


def test_trimer_fixed_point_contract():
    out = last_json(run("trimer", "fixed-point", "--epsilon", "0.01", "--delta", "0.1", "--k", "1",
                         "--json"))
    assert set(out) >= {"r_star", "c_star", "gamma_min", "growth_rate", "omega_rd"}
    assert abs(out["gamma_min"] - 3.97708) < 1e-5


def test_trimer_trajectory_contract():
    out = last_json(run("trimer", "trajectory", "--epsilon", "0.01", "--delta", "0.1", "--k", "1",
                         "--t-end", "10000", "--initial", "floquet", "--json"))
    assert len(out["steady_amplitude"]) == 3
    assert all(abs(a / out["r_star"] - 1) < 5e-3 for a in out["steady_amplitude"])
    assert out["delta_phi_max"] < 1e-3


@pytest.mark.slow
def test_trimer_other_subcommands(tmp_path):
    out = last_json(run("trimer", "floquet", "--json"))
    assert abs(out["growth_rate_floquet"] / out["growth_rate_averaging"] - 1) < 1e-3
    out = last_json(run("trimer", "period", "--epsilon", "0", "--delta", "0.6", "--r0", "0.4",
                         "--json"))
    assert out["orbit"] == "closed" and abs(out["T_elliptic"] / out["T_quadrature"] - 1) < 1e-9
    out = last_json(run("trimer", "sweep", "--param", "delta", "--values", "0.1", "0.2",
                         "--t-end", "3000", "--json"))
    assert len(out["steady_amplitude"]) == 2 and len(out["r_star"]) == 2
    out = last_json(run("trimer", "basin", "--epsilon", "0.06", "--delta", "0.6", "--points", "4",
                         "--t-end", "300", "--json"))
    assert len(out["evaluations"]) == 8 and out["evaluations"][0][0] == 2.5
    ok = [p for p, f in out["evaluations"] if f == 0]
    assert max(ok, default=0.0) <= out["p_basin"]


@pytest.mark.parametrize("args, needle", [
    (["trimer", "fixed-point", "--epsilon", "-1"], "must be ≥ 0"),
    (["trimer", "trajectory", "--t-end", "-5"], "must be > 0"),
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


@pytest.mark.slow
def test_full_plate_simulate_through_the_cli_equals_the_python_api(tmp_path):
    from fem.config import SimulationConfig
    from fem.transient import simulate
    args = dict(mesh="coarse", delta_prime=0.1, duration_us=0.2, steps_per_period=40,
                prewarp_modes=6, initial="ccw", initial_amplitude_nm=1.0)
    out = last_json(run("simulate", *[f"--{k.replace('_', '-')}={v}" for k, v in args.items()],
                        "-o", tmp_path / "cli", "--quiet", "--json"))
    assert out["status"] == "completed" and out["model"] == "fem"
    api = simulate(SimulationConfig(**args), progress=False)
    with np.load(tmp_path / "cli.npz") as d:      # the eigensolver's start vector differs
        assert np.allclose(d["w_nm"], api.w_nm, rtol=0, atol=1e-8 * np.abs(api.w_nm).max())


@pytest.mark.slow
def test_a_failed_run_exits_1_with_its_files_written(tmp_path):
    r = run("simulate", "--mesh", "coarse", "--delta-prime", "0.1", "--duration-us", "0.05",
            "--initial", "ccw", "--initial-amplitude-nm", "900", "--prewarp-modes", "6", "-o",
            tmp_path / "run", "--quiet", "--json")
    assert r.returncode == 1
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["status"] == "failed" and out["message"]
    assert json.loads((tmp_path / "run.json").read_text())["status"] == "failed"


@pytest.mark.parametrize("toml, needle", [
    ('bogus = 1\n', "unknown key 'bogus'"),
    ('delta_prime = 0.1\nduration_us = 1\nnonlinear = "no"\n', "nonlinear must be bool"),
    ('delta_prime = 0.1\nduration_us = 1\nsteps_per_period = 50.5\n', "must be int"),
    ('delta_prime = [0.1\n', "config.toml"),
])
def test_config_file_errors_are_one_line(tmp_path, toml, needle):
    (tmp_path / "config.toml").write_text(toml)
    r = run("simulate", "--config", tmp_path / "config.toml", "-o", tmp_path / "x", cwd=tmp_path)
    assert_one_line_error(r, needle)
    assert not list(tmp_path.glob("x*"))


def test_config_file_takes_every_field_and_flags_override_it(tmp_path):
    (tmp_path / "run.toml").write_text(
        'mesh = "coarse"\ndelta_prime = 0.05\nduration_us = 0.02\nprestress_model = "prescribed"\n'
        'prewarp_modes = 0\nfrequency_correction = false\nnewton_tol = 1e-7\n'
        'steps_per_period = 30\n')
    last_json(run("simulate", "--config", tmp_path / "run.toml", "--delta-prime", "0.07", "-o",
                  tmp_path / "run", "--quiet", "--json"))
    cfg = json.loads((tmp_path / "run.json").read_text())["config"]
    assert cfg["delta_prime"] == 0.07 and cfg["prestress_model"] == "prescribed"
    assert cfg["newton_tol"] == 1e-7 and cfg["frequency_correction"] is False


@pytest.mark.slow
def test_modes_export_png_and_convergence(tmp_path):
    import meshio
    out = last_json(run("modes", "--mesh", "coarse", "--n", "6", "--export", tmp_path / "m.vtu",
                        "--png", tmp_path / "m.png", "--json"))
    assert out["files"] == [str(tmp_path / "m.vtu"), str(tmp_path / "m.png")]
    back = meshio.read(tmp_path / "m.vtu")
    assert {f"mode_{i}" for i in range(6)} <= set(back.point_data)
    assert (tmp_path / "m.png").read_bytes()[:4] == b"\x89PNG"
    conv = last_json(run("modes", "--mesh", "coarse", "--convergence", "--scales", "1.0", "0.8",
                         "0.64", "--n", "4", "--json"))
    w0 = [row[0] for row in conv["omega_rad_per_us"]]
    assert conv["triangles"] == sorted(conv["triangles"]) and np.all(np.diff(w0) < 0)
    assert 2.0 < conv["observed_order"][0] < 4.0
    ext = conv["extrapolated_omega_rad_per_us"][0]
    assert ext < w0[-1] and abs(ext / 52.12454 - 1) < 5e-4   # the converged ω0 (docs/convergence.md)
