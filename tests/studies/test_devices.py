"""Device files (fem/device.py, ``--device``): the example devices describe what they
say, the paper's trimer device is today's defaults, flags override a device, and a bad
device file is a one-line error with exit code 2."""
import json
from pathlib import Path

import pytest

from fem.config import SimulationConfig
from fem.device import Device

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "devices"


def test_the_paper_device_is_todays_defaults():
    d = Device.read(EXAMPLES / "trimer-paper.toml")
    assert d.preset() == "paper" and d.mesh() == "paper"
    fields = d.config_fields()
    cfg, default = SimulationConfig.from_dict(fields), SimulationConfig()
    assert cfg.device["name"] == "trimer-paper"
    assert cfg.key() == default.key()            # the record is not part of the physics
    for name in ("mesh", "material", "sigma0_pa", "prestress_model", "q_factor", "delta_prime"):
        assert getattr(cfg, name) == getattr(default, name), name


def test_the_example_devices_parse():
    ring5 = Device.read(EXAMPLES / "ring5.toml")
    g = ring5.spec.geometry
    assert (g.resonators, g.side_um, g.hole_side_um) == (5, 11.0, 4.0)
    assert ring5.preset() is None and ring5.fields["q_factor"] == 100.0
    assert ring5.modes == 61
    sin = Device.read(EXAMPLES / "sin-trimer.toml")
    assert sin.material.thickness_nm == 50.0 and sin.fields["sigma0_pa"] > 1e8
    assert sin.modes is None


@pytest.mark.parametrize("argv, modes", [
    (["steady", "--model", "modal"], 61),
    (["steady", "--model", "modal", "--modes", "40"], 40),
    (["simulate", "--model", "modal", "-o", "R"], 61),
    (["reproduce", "-o", "R"], 61),
])
def test_a_devices_mode_count_is_the_modal_default_and_a_flag_overrides_it(argv, modes):
    from studies.cli import build_parser
    from studies.commands.common import apply_device, given_flags

    argv = [*argv, "--device", str(EXAMPLES / "ring5.toml")]
    parser = build_parser()
    args = parser.parse_args(argv)
    args.given = given_flags(parser, argv)
    apply_device(args)
    assert args.modes == modes


def test_a_devices_mode_count_goes_with_it_into_a_sweep_case():
    from studies.sweepchecks import with_device

    fields, _ = with_device({"device": str(EXAMPLES / "ring5.toml"), "delta_prime": 0.2})
    assert fields["modes"] == 61 and fields["delta_prime"] == 0.2
    own, _ = with_device({"device": str(EXAMPLES / "ring5.toml"), "modes": 40})
    assert own["modes"] == 40


@pytest.mark.parametrize("body, message", [
    ("[geometry]\nsides = 3\n", "unknown key 'sides' in [geometry]"),
    ("[geometri]\n", "unknown section or key 'geometri'"),
    ("[geometry]\nresonators = 2\n", "N >= 3"),
    ("[geometry]\nside_um = 11.0\nhole_side_um = 9.0\nresonators = 5\n", "not strictly inside"),
    ("[material]\npreset = \"gold\"\n", "unknown material preset 'gold'"),
    ("[pump]\ndetuning = 1.01\ngamma_rad_per_us = 100.0\n", "gamma_rad_per_us or detuning, not both"),
    ("[damping]\nq_factor = \"high\"\n", "must be a number"),
    ("[modal]\nmodes = 2\n", "[modal] modes must be 3 to 200"),
    ("[modal]\nmodes = 40.5\n", "must be an integer"),
    ("[geometry\n", "device"),
])
def test_a_bad_device_file_is_a_one_line_error(cli_here, tmp_path, body, message):
    path = tmp_path / "bad.toml"
    path.write_text(body)
    r = cli_here("modes", "--device", path, "--json")
    assert r.returncode == 2 and r.stdout == ""
    assert len(r.stderr.strip().splitlines()) == 1 and message in r.stderr, r.stderr


def test_a_missing_device_file_is_a_one_line_error(cli_here, tmp_path):
    r = cli_here("modes", "--device", tmp_path / "none.toml")
    assert r.returncode == 2 and "no device file" in r.stderr


@pytest.mark.slow
def test_modes_of_a_device_and_flags_over_it(cli_here, tmp_path):
    """The ring's modes through its device (coarse grading), and a flag beside the device
    wins: --sigma0-pa lowers every frequency as √σ0 nearly does."""
    path = tmp_path / "ring5c.toml"
    path.write_text((EXAMPLES / "ring5.toml").read_text().replace('mesh = "paper"',
                                                                   'mesh = "coarse"'))
    a = json.loads(cli_here("modes", "--device", path, "--n", 6, "--json").stdout.splitlines()[-1])
    assert a["resonators"] == 5 and a["pumped_doublet"]["modes"] == [3, 4]
    assert a["symmetry_m"] == [0, 1, 1, 2, 2, None]
    b = json.loads(cli_here("modes", "--device", path, "--n", 6, "--sigma0-pa", 5e6,
                            "--json").stdout.splitlines()[-1])
    ratio = b["omega_rad_per_us"][0] / a["omega_rad_per_us"][0]
    assert 0.70 < ratio < 0.72                    # √(1/2) = 0.707 for a pure membrane


def test_a_device_with_the_discrete_model_is_refused(cli_here):
    r = cli_here("steady", "--model", "trimer", "--device", EXAMPLES / "ring5.toml", "--json")
    assert r.returncode == 2 and "describes a plate" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_a_pump_detuning_sets_gamma_and_a_pump_flag_overrides_it(cli_here, tmp_path):
    """``[pump] detuning = d`` pumps at Γ = 2ω1·d (the modal run's own ω1); ``--gamma-rad-per-us``
    beside it wins; ``steady`` on the device is the steady state at that explicit Γ; the
    checkpoint key of a run that sets no detuning is the one it had before the field."""
    device = tmp_path / "d.toml"
    device.write_text('[geometry]\nmesh = "coarse"\n[pump]\ndelta_prime = 0.1\ndetuning = 1.01\n')
    run = json.loads(cli_here("simulate", "--model", "modal", "--device", device, "--duration-us",
                              "0.2", "--quiet", "-o", tmp_path / "r", "--json").stdout.splitlines()[-1])
    assert run["gamma_rad_per_us"] == pytest.approx(2.02 * run["omega1_rad_per_us"], rel=1e-12)
    over = json.loads(cli_here("simulate", "--model", "modal", "--device", device, "--duration-us",
                               "0.2", "--gamma-rad-per-us", "100", "--quiet", "-o", tmp_path / "s",
                               "--json").stdout.splitlines()[-1])
    assert over["gamma_rad_per_us"] == 100.0
    steady = [json.loads(cli_here("steady", "--model", "modal", *args, "--modes", "12",
                                  "--json").stdout.splitlines()[-1])
              for args in (("--device", device), ("--mesh", "coarse", "--delta-prime", "0.1",
                                                   "--gamma-rad-per-us",
                                                   repr(run["gamma_rad_per_us"])))]
    assert steady[0]["amplitude_nm"] == pytest.approx(steady[1]["amplitude_nm"], rel=1e-12)
    import hashlib
    later = ("detuning", "drives", "temperature_k", "seed")     # fields added since keys were
    before = {k: v for k, v in SimulationConfig().to_dict().items()       # the fields' absence
              if k not in ("checkpoint_interval_us", "device") + later}
    assert SimulationConfig().key() == hashlib.sha256(
        json.dumps(before, sort_keys=True).encode()).hexdigest()[:16]
    for changed in (dict(detuning=1.0), dict(drives=["0:1e-5:54"]), dict(temperature_k=300.0),
                    dict(seed=1)):
        assert SimulationConfig(**changed).key() != SimulationConfig().key(), changed
