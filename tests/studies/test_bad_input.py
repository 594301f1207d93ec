"""Bad input, as a new user types it: every case ends in one line on stderr, exit code 2,
no traceback, and no output file left behind. Grouped by class (docs/reliability.md)."""
import json
import os

import numpy as np
import pytest
from clihelpers import assert_one_line_error, run_cli

from studies.cli import build_parser

SIM = ["simulate", "--mesh", "coarse", "--duration-us", "0.05", "--delta-prime", "0.1"]
MODAL = SIM + ["--model", "modal"]


def _inputs(d):
    """The files the cases read, made in the case's own folder."""
    (d / "adir").mkdir()
    (d / "afile").write_text("x")
    (d / "trunc.npz").write_bytes(b"PK\x03\x04\x14\x00truncated")
    np.savez(d / "plain.npz", x=np.ones(3))
    (d / "notfit.json").write_text('{"alpha": 1}')
    (d / "trunc_fit.json").write_text('{"alpha": 0.05, "delta"')
    (d / "plain.ckpt.npz").write_bytes((d / "plain.npz").read_bytes())
    t = np.arange(0, 3, 0.01)
    rows = "\n".join(f"{a:.3f},{np.cos(a):.4f},{np.sin(a):.4f},{np.cos(2 * a):.4f}" for a in t)
    for name, header in {"foo.csv": "foo,bar,baz,qux", "ms.csv": "time_ms,w0_nm,w1_nm,w2_nm",
                         "unit.csv": "time_fortnights,w0_nm,w1_nm,w2_nm",
                         "two.csv": "time_us,w0_nm,w1_nm,w5_nm",
                         "mixed.csv": "time_us,w0_nm,w1_pm,w2_nm"}.items():
        (d / name).write_text(header + "\n" + rows + "\n")
    # settled at ω1 = 1.05 rad/µs, phases evenly spaced, amplitudes 1 / 1.2 / 0.9: non-chiral
    t = np.arange(0, 300, 0.05)
    (d / "nonchiral.csv").write_text("time_us,w0_nm,w1_nm,w2_nm\n" + "\n".join(
        f"{a:.3f}," + ",".join(f"{amp * np.cos(1.05 * a - 2 * np.pi * j / 3):.6f}"
                               for j, amp in enumerate((1, 1.2, 0.9))) for a in t) + "\n")
    from runfiles import RunPaths, RunRecord, write_run
    write_run(RunPaths.from_prefix(d / "decayed"), RunRecord(
        t, np.zeros((3, len(t))), {"config": {"delta_prime": 0.07},
                                   "results": {"end_state": {"state": "decayed"}}}))
    (d / "detuned.toml").write_text('[geometry]\nmesh = "coarse"\n[pump]\ndetuning = 1.01\n')
    (d / "comment.csv").write_text("# only a comment\n")
    (d / "noheader.csv").write_text(rows + "\n")
    (d / "meshdir.vtu").mkdir()
    from meshes import preset_path
    (d / "nosidecar.vtu").write_bytes(preset_path("coarse").read_bytes())
    (d / "nosidecar.json").write_text("{}")
    (d / "othergeo.vtu").write_bytes(preset_path("coarse").read_bytes())
    meta = json.loads(preset_path("coarse").with_suffix(".json").read_text())
    meta["geometry"]["side_um"] *= 1.1                # a sidecar of another plate
    (d / "othergeo.json").write_text(json.dumps({"geometry": meta["geometry"]}))
    (d / "bad.toml").write_text("delta_prime = [0.1\n")
    (d / "typed.toml").write_text('delta_prime = 0.1\nduration_us = 0.05\nnonlinear = "no"\n')
    (d / "steps.toml").write_text('delta_prime = 0.1\nduration_us = 0.05\nsteps_per_period = 50.5\n')
    (d / "unknown.toml").write_text('delta_prime = 0.1\nduration_us = 0.05\ncolour = "red"\n')
    for name, text in (("s_string", 'kind = "trimer"\n[fixed]\nepsilon = "0.1"\n'),
                       ("s_dt", 'kind = "trimer"\n[fixed]\ndt = 0\n'),
                       ("s_even", 'kind = "trimer"\n[grid]\nn = [3, 4]\n'),
                       ("s_noq", 'kind = "threshold"\n[fixed]\nmesh = "coarse"\n'),
                       ("s_model", 'kind = "simulate"\n[fixed]\nmodel = "nope"\n'),
                       ("s_fem", 'kind = "steady"\n[fixed]\nmodel = "fem"\ndelta_prime = 0.1\n')):
        (d / f"{name}.toml").write_text(text)
    sweep = 'kind = "trimer"\n[fixed]\nepsilon = 0.01\ndelta = 0.1\n[plot]\nkind = "xy"\nx = "delta"\n'
    modal = 'kind = "simulate"\n[fixed]\nmodel = "modal"\ndelta_prime = 0.1\n[plot]\n'
    for name, text in (("p_kind", sweep.replace('"xy"', '"pie"')),
                       ("p_key", sweep + 'y = "steady_amplitude_0"\ncurve = "c.csv"\n'),
                       ("p_noy", sweep),
                       ("p_col", sweep.replace('x = "delta"', 'x = "nonsense"') + 'y = "r_star"\n'),
                       ("p_fit", modal + 'kind = "amplitude"\nfit_delta_prime = 0.2\n'),
                       ("p_curve", modal + 'kind = "amplitude"\ncurve = "missing.csv"\n')):
        (d / f"{name}.toml").write_text(text)
    fit = {"alpha": 0.05, "delta": 0.09, "epsilon": 0.0105, "omega": 1.05, "R_star_nm": 2.5,
           "source": {"config": {"delta_prime": 0.0}}}
    (d / "unpumped_fit.json").write_text(json.dumps(fit))
    for name, extra in (("noext", {"model": "extended"}),
                        ("abc", {"model": "extended",
                                 "extended": {"delta_prime": 0.1, "internal_resonance": "abc"}}),
                        ("nan", {"alpha": float("nan")})):
        (d / f"{name}_fit.json").write_text(json.dumps(dict(fit, **extra)))
    (d / "sweep.toml").write_text(sweep + 'y = "steady_amplitude_0"\n')
    for name, y, table in (("empty", "steady_amplitude_0", "case,status,delta\n"),
                           ("nocolumn", "nope", "case,status,delta\n0,done,0.1\n")):
        (d / name).mkdir()
        (d / name / "spec.toml").write_text(sweep + f'y = "{y}"\n')
        (d / name / "table.csv").write_text(table)


MAP = ["map", "--model", "trimer"]
RESPONSE = ["response", "--model", "trimer", "--state", "zero", "--delta-prime", "0.01",
            "--drive-region", "0"]
MODAL_SIM = ["simulate", "--model", "modal", "--mesh", "coarse", "--delta-prime", "0.1",
             "--duration-us", "1"]
CASES = {
    # 1. outputs that cannot be written, refused before any work
    "prefix is a directory": (SIM + ["-o", "adir"], "is a directory"),
    "prefix ends in a slash": (SIM + ["-o", "newdir/"], "is a directory"),
    "prefix under a file": (SIM + ["-o", "afile/run"], "which is a file"),
    "empty prefix": (SIM + ["-o", ""], "empty"),
    "modal prefix under a file": (MODAL + ["-o", "afile/run"], "which is a file"),
    "mesh -o a directory": (["mesh", "-o", "adir"], "is a directory"),
    "mesh -o not .vtu": (["mesh", "-o", "m.txt"], ".vtu"),
    "mesh -o under a file": (["mesh", "-o", "afile/m.vtu"], "which is a file"),
    "fit -o under a file": (["fit", "ms.csv", "-o", "afile/fit.json"], "which is a file"),
    "fit --plot a directory": (["fit", "ms.csv", "--plot", "adir"], "is a directory"),
    "modes --png a directory": (["modes", "--mesh", "coarse", "--png", "adir"], "is a directory"),
    "modes --export not vtu": (["modes", "--mesh", "coarse", "--export", "m.txt"], ".vtu or .xdmf"),
    "modes --export under a file": (["modes", "--mesh", "coarse", "--export", "afile/m.vtu"],
                                    "which is a file"),
    "trimer -o a directory": (["trimer", "trajectory", "--t-end", "10", "-o", "adir"],
                              "is a directory"),
    "figures -o a file": (["figures", "threepanel", "-o", "afile"], "not a directory"),
    # 2. truncated or foreign files
    "truncated initial run": (SIM + ["--initial-run", "trunc.npz", "-o", "r"], "not a readable"),
    "plain npz as initial run": (SIM + ["--initial-run", "plain.npz", "-o", "r"], "not a run file"),
    "missing initial run": (SIM + ["--initial-run", "none.npz", "-o", "r"], "no run file"),
    "plain npz as checkpoint": (SIM + ["-o", "plain", "--resume"], "not a chiral-plates checkpoint"),
    "truncated fit trace": (["fit", "trunc.npz"], "not a readable"),
    "foreign npz as fit trace": (["fit", "plain.npz"], "not a run file"),
    "missing fit trace": (["fit", "missing"], "no run file"),
    "mesh path is a directory": (["modes", "--mesh", "meshdir.vtu"], "is a directory"),
    "mesh file of another kind": (["modes", "--mesh", "afile"], "mesh"),
    "sidecar without geometry": (["modes", "--mesh", "nosidecar.vtu"], "sidecar"),
    "mesh not of its sidecar's plate": (["modes", "--mesh", "othergeo.vtu"],
                                        "does not match the plate geometry"),
    "predict a truncated fit": (["predict", "trunc_fit.json", "--delta-prime-to", "0.2"],
                                "not readable JSON"),
    "predict a foreign json": (["predict", "notfit.json", "--delta-prime-to", "0.2"], "not a fit"),
    "predict a missing fit": (["predict", "none.json", "--delta-prime-to", "0.2"], "no fit file"),
    "config is a directory": (["simulate", "--config", "adir", "-o", "r"], "adir"),
    "config is not TOML": (["simulate", "--config", "bad.toml", "-o", "r"], "bad.toml"),
    "missing config": (["simulate", "--config", "none.toml", "-o", "r"], "no config file"),
    # 3. invalid physics or settings
    "δ′ = 1": (SIM[:-2] + ["--delta-prime", "1", "-o", "r"], "delta_prime must lie in [0, 1)"),
    "δ′ = 1.5 (modal)": (MODAL[:-4] + ["--model", "modal", "--delta-prime", "1.5", "-o", "r"],
                         "delta_prime must lie in [0, 1)"),
    "δ′ negative": (SIM[:-2] + ["--delta-prime", "-0.1", "-o", "r"], "delta_prime"),
    "duration inf": (SIM + ["--duration-us", "inf", "-o", "r"], "must be finite"),
    "duration 1e12": (SIM + ["--duration-us", "1e12", "-o", "r"], "samples exceeds"),
    "duration zero": (SIM + ["--duration-us", "0", "-o", "r"], "duration_us must be positive"),
    "q NaN": (SIM + ["--q-factor", "nan", "-o", "r"], "must be finite"),
    "q negative": (SIM + ["--q-factor", "-5", "-o", "r"], "q_factor must be positive"),
    "rho_inf 2": (SIM + ["--rho-inf", "2", "-o", "r"], "rho_inf"),
    "steps 50.5": (SIM + ["--steps-per-period", "50.5", "-o", "r"], "expected an integer"),
    "steps 2": (SIM + ["--steps-per-period", "2", "-o", "r"], "steps_per_period"),
    "TOML bool as string": (["simulate", "--config", "typed.toml", "-o", "r"], "must be bool"),
    "TOML int as float": (["simulate", "--config", "steps.toml", "-o", "r"], "must be int"),
    "TOML unknown key": (["simulate", "--config", "unknown.toml", "-o", "r"], "unknown key"),
    "modes -3": (MODAL + ["--modes", "-3", "-o", "r"], "must be ≥ 3"),
    "modes 0": (MODAL + ["--modes", "0", "-o", "r"], "must be ≥ 3"),
    "modes without modal": (SIM + ["--modes", "12", "-o", "r"], "--model modal"),
    "resume a modal run": (MODAL + ["--resume", "-o", "r"], "--resume is for the full plate"),
    "checkpoint interval -1": (SIM + ["--checkpoint-interval-us", "-1", "-o", "r"],
                               "checkpoint_interval_us must be positive"),
    "checkpoint interval NaN": (SIM + ["--checkpoint-interval-us", "nan", "-o", "r"],
                                "must be finite"),
    "output interval > duration": (SIM + ["--output-interval-us", "1", "-o", "r"],
                                   "at most duration_us"),
    "output interval 1e-9": (SIM + ["--output-interval-us", "1e-9", "-o", "r"], "samples exceeds"),
    "snapshots every 1e-9": (SIM + ["--snapshot-interval-us", "1e-9", "-o", "r"], "snapshots exceed"),
    "initial amplitude negative": (SIM + ["--initial-amplitude-nm", "-1", "-o", "r"],
                                   "initial_amplitude_nm"),
    "initial amplitude 5 µm": (SIM + ["--initial-amplitude-nm", "5000", "-o", "r"],
                               "initial_amplitude_nm"),
    "initial unknown": (SIM + ["--initial", "sideways", "-o", "r"], "unknown initial condition"),
    "newton tol 0": (SIM + ["--newton-tol", "0", "-o", "r"], "newton_tol"),
    "sigma0 negative": (SIM + ["--sigma0-pa=-1e7", "-o", "r"], "sigma0_pa"),
    "gamma zero": (SIM + ["--gamma-rad-per-us", "0", "-o", "r"], "gamma_rad_per_us"),
    "method unknown": (SIM + ["--method", "euler", "-o", "r"], "invalid choice"),
    "missing δ′": (["simulate", "--mesh", "coarse", "--duration-us", "1", "-o", "r"],
                   "--delta-prime is required"),
    "modes --n 100000": (["modes", "--mesh", "coarse", "--n", "100000"], "must be ≤ 500"),
    "modes thickness 0": (["modes", "--mesh", "coarse", "--thickness-nm", "0"], "must be > 0"),
    "modes Poisson 0.5": (["modes", "--mesh", "coarse", "--poisson-ratio", "0.5"], "must be < 0.5"),
    "modal-parameters Q 0": (["modal-parameters", "--mesh", "coarse", "--q-factor", "0"],
                             "must be > 0"),
    "mesh hole too big": (["mesh", "--hole-side-um", "9", "-o", "m.vtu"], "not strictly inside"),
    "mesh side NaN": (["mesh", "--side-um", "nan", "-o", "m.vtu"], "must be finite"),
    "predict δ′ to 1.2": (["predict", "notfit.json", "--delta-prime-from", "0.1", "--delta-prime-to",
                           "1.2"], "not a fit"),
    "predict δ′ from 0": (["predict", "notfit.json", "--delta-prime-from", "0", "--delta-prime-to",
                           "0.2"], "must be > 0"),
    "predict nothing": (["predict", "notfit.json"], "not a fit"),
    "trimer ring of 4": (["trimer", "fixed-point", "--n", "4"], "odd number"),
    "trimer gamma 0": (["trimer", "floquet", "--gamma", "0"], "must be > 0"),
    "trimer alpha 0": (["trimer", "fixed-point", "--alpha", "0"], "must be > 0"),
    "trimer dt 0": (["trimer", "trajectory", "--dt", "0"], "must be > 0"),
    "trimer window 0": (["trimer", "trajectory", "--window", "0"], "must be > 0"),
    "trimer window > t_end": (["trimer", "trajectory", "--t-end", "100", "--window", "200"],
                              "--window at most t_end"),
    "trimer t_end inf": (["trimer", "trajectory", "--t-end", "inf"], "must be finite"),
    "trimer period r0 NaN": (["trimer", "period", "--epsilon", "0", "--r0", "nan"], "must be finite"),
    "trimer period damped": (["trimer", "period", "--r0", "0.3"], "undamped"),
    "trimer basin 0 points": (["trimer", "basin", "--points", "0"], "must be ≥ 1"),
    "trimer basin below threshold": (["trimer", "basin", "--epsilon", "0.2"], "below threshold"),
    "trimer sweep N 0.5": (["trimer", "sweep", "--param", "k", "--range", "0", "1", "0.5"],
                           "whole number"),
    "trimer sweep nothing": (["trimer", "sweep", "--param", "k"], "--values"),
    "trimer sweep negative k": (["trimer", "sweep", "--param", "k", "--values", "-1"],
                                "non-negative"),
    "fit ω1 1e6": (["fit", "ms.csv", "--omega0-rad-per-us", "52", "--omega1-rad-per-us", "1e6"],
                   "not a trimer's spectrum"),
    "fit window backwards": (["fit", "ms.csv", "--growth-window", "5", "4"], "T0 < T1"),
    "fit extended without global": (["fit", "ms.csv", "--model", "extended", "--no-global"],
                                    "drop --no-global"),
    "fit extended on a CSV": (["fit", "ms.csv", "--model", "extended"], "a CSV carries neither"),
    "figures unknown": (["figures", "nosuch"], "unknown figure"),
    # 4. trace CSV headers read by name
    "CSV foreign columns": (["fit", "foo.csv", "--omega0-rad-per-us", "52", "--omega1-rad-per-us",
                             "54"], "unknown column 'foo'"),
    "CSV unit against the header": (["fit", "ms.csv", "--time-unit", "us"],
                                    "gives the time in ms"),
    "CSV unknown unit": (["fit", "unit.csv"], "unknown time unit"),
    "CSV gap in regions": (["fit", "two.csv"], "need displacement columns"),
    "CSV mixed units": (["fit", "mixed.csv"], "different units"),
    "fit a non-chiral run": (["fit", "nonchiral.csv", "--omega0-rad-per-us", "1",
                              "--omega1-rad-per-us", "1.05", "-o", "fit.json"],
                             "ends non-chiral (amplitudes 1 / 1.2 / 0.9 nm"),
    "CSV only a comment": (["fit", "comment.csv"], "no header"),
    "CSV without header": (["fit", "noheader.csv"], "no header"),
    # 9. argparse's own errors take the same path
    "unknown flag": (["modes", "--frobnicate"], "unrecognized arguments"),
    "no subcommand": ([], "required"),
    # steady states
    "steady δ′ ≥ 1": (["steady", "--model", "modal", "--mesh", "coarse", "--delta-prime", "1.5"],
                     "must be < 1"),
    "steady below threshold": (["steady", "--model", "modal", "--mesh", "coarse",
                                "--delta-prime", "0.001"], "below the parametric threshold"),
    "steady bad branch": (["steady", "--model", "trimer", "--branch", "sideways"], "invalid choice"),
    # a flag of another model would be ignored: refused, naming it
    "steady trimer with plate flags": (["steady", "--model", "trimer", "--mesh", "nope",
                                        "--q-factor", "5"], "--mesh, --q-factor: a flag of the plate"),
    "steady modal with trimer flags": (["steady", "--model", "modal", "--delta-prime", "0.1",
                                        "--eps", "0.5"], "--epsilon: a flag of the discrete"),
    "tongue trimer with --gamma": (["tongue", "--model", "trimer", "--gamma", "3", "-o", "t"],
                                   "--gamma: the tongue sweeps"),
    "continuation trimer with --q-factor": (["continuation", "--model", "trimer", "--parameter",
                                             "detuning", "--from", "0.9", "--to", "1.1",
                                             "--q-factor", "3", "-o", "c"], "--q-factor"),
    # far off resonance Newton falls to the zero state: refused, not called chiral
    "steady zero state": (["steady", "--model", "trimer", "--gamma", "50"],
                          "converged to the zero state"),
    "continuation empty range": (["continuation", "--model", "trimer", "--parameter", "delta-prime",
                                  "--from", "0.1", "--to", "0.1", "-o", "c"], "must differ"),
    "continuation start outside": (["continuation", "--model", "trimer", "--parameter", "detuning",
                                    "--from", "0.9", "--to", "1.1", "--start", "2", "-o", "c"],
                                   "lie between them"),
    "continuation transients missing": (["continuation", "--model", "trimer", "--parameter",
                                         "delta-prime", "--from", "0.05", "--to", "0.1",
                                         "--transients", "MISSING", "-o", "c"], "MISSING"),
    "continuation transients no amplitude": (["continuation", "--model", "trimer", "--parameter",
                                              "delta-prime", "--from", "0.05", "--to", "0.1",
                                              "--transients", "decayed", "-o", "c"],
                                             "no steady amplitude to mark"),
    "continuation fem with transients": (["continuation", "--model", "fem", "--parameter",
                                          "delta-prime", "--from", "0.05",
                                          "--to", "0.1", "--transients", "x", "-o", "c"],
                                         "--transients marks runs"),
    "continuation fem both branches": (["continuation", "--model", "fem", "--parameter",
                                        "delta-prime", "--from", "0.15", "--to", "0.2",
                                        "--branch", "both", "-o", "c"],
                                       "follows one branch (chiral or non-chiral)"),
    "tongue reversed": (["tongue", "--model", "trimer", "--detuning", "1.02", "0.98", "5", "-o", "t"],
                        "LO < HI"),
    # reproduce and sweeps
    "reproduce bad mesh": (["reproduce", "--mesh", "nope", "-o", "r"], "neither a preset"),
    "reproduce output is a file": (["reproduce", "-o", "afile"], "not a directory"),
    "reproduce a detuned device": (["reproduce", "--device", "detuned.toml", "-o", "r"],
                                   "reproduce is the paper's resonant workflow"),
    "reproduce too few modes": (["reproduce", "--modes", "2", "-o", "r"], "must be ≥ 3"),
    "sweep missing spec": (["sweep", "missing.toml"], "no sweep spec"),
    "sweep spec not TOML": (["sweep", "afile"], "afile"),
    "sweep spec not a sweep": (["sweep", "unknown.toml"], "unknown key(s)"),
    "sweep-plot not a sweep": (["sweep-plot", "adir"], "not a sweep folder"),
    "sweep-plot of an empty table": (["sweep-plot", "empty"], "no finished case"),
    "sweep-plot of a missing column": (["sweep-plot", "nocolumn"], "names no column"),
    "sweep -o empty": (["sweep", "sweep.toml", "-o", ""], "output folder is empty"),
    # a sweep spec is checked whole before any cluster starts (studies/sweepchecks.py)
    "sweep a string for a number": (["sweep", "s_string.toml"], "case 0: epsilon must be a number"),
    "sweep dt = 0": (["sweep", "s_dt.toml"], "dt must be positive"),
    "sweep an even ring": (["sweep", "s_even.toml"], "case 1: a chiral ring needs an odd"),
    "sweep threshold without Q": (["sweep", "s_noq.toml"], "needs q_factor"),
    "sweep unknown model": (["sweep", "s_model.toml"], "model must be one of fem, modal"),
    "sweep steady on fem": (["sweep", "s_fem.toml"], "model must be one of modal, trimer"),
    "sweep [plot] of an unknown kind": (["sweep", "p_kind.toml"], "[plot] kind must be one of"),
    "sweep [plot] key of another kind": (["sweep", "p_key.toml"], "reads no curve"),
    "sweep [plot] xy without y": (["sweep", "p_noy.toml"], "needs x and y"),
    "sweep [plot] fit δ′ of no case": (["sweep", "p_fit.toml"], "is the δ′ of no case"),
    "sweep [plot] x names no column": (["sweep", "p_col.toml", "-o", "OUT"],
                                       "x = 'nonsense' names no column this sweep writes"),
    "sweep [plot] missing curve": (["sweep", "p_curve.toml"], "no such file"),
    "sweep port out of range": (["sweep", "sweep.toml", "--scheduler", "tcp://127.0.0.1:99999"],
                                "port in 1–65535"),
    "sweep scheduler without port": (["sweep", "sweep.toml", "--scheduler", "tcp://host"],
                                     "expected tcp://HOST:PORT"),
    "predict an extended fit without singlets": (["predict", "noext_fit.json",
                                                  "--delta-prime-from", "0.1", "--delta-prime-to",
                                                  "0.2"], "without its extended section"),
    "predict singlets not a list": (["predict", "abc_fit.json", "--delta-prime-from", "0.1",
                                     "--delta-prime-to", "0.2"], "must be a list of singlets"),
    "predict a fit with NaN": (["predict", "nan_fit.json", "--delta-prime-from", "0.1",
                                "--delta-prime-to", "0.2"], "alpha must be finite numbers"),
    "predict from an unpumped run": (["predict", "unpumped_fit.json", "--delta-prime-to", "0.2",
                                      "--use", "windowed"], "no δ′ to scale"),
    # response (docs/response.md) and the drives of simulate and trimer trajectory
    "response a plate flag on the ring": (RESPONSE + ["--from-omega", "1.9", "--to-omega", "2.1",
                                                      "--mesh", "coarse", "-o", "R"],
                                          "--mesh: not a flag of --model trimer"),
    "response drive region of no resonator": (RESPONSE[:-1] + ["3", "--from-omega", "1.9",
                                                               "--to-omega", "2.1", "-o", "R"],
                                              "the device has resonators 0 … 2"),
    "response an empty range": (RESPONSE + ["--from-omega", "2.1", "--to-omega", "1.9", "-o",
                                            "R"], "must be below --to-omega"),
    "response no range": (RESPONSE + ["-o", "R"], "--from-omega and --to-omega are required"),
    "response the ring's --delta": (RESPONSE + ["--delta", "0.1", "-o", "R"],
                                    "the ring's δ is --delta-prime here"),
    "response fem with a region drive": (["response", "--model", "fem", "--mesh", "coarse",
                                          "--state", "chiral", "--delta-prime", "0.1",
                                          "--drive-region", "0", "--from-rad-per-us", "54",
                                          "--to-rad-per-us", "55", "--drive-shape", "region",
                                          "-o", "R"], "--drive-shape region is --model modal's"),
    "simulate a drive not R:F:W": (MODAL_SIM + ["--drive", "0:1", "-o", "r"],
                                   "is not REGION:FORCE:OMEGA"),
    "simulate a drive on the full plate": (["simulate"] + MODAL_SIM[3:] + ["--drive", "0:1:50", "-o", "r"],
                                           "are for --model modal"),
    "simulate a negative temperature": (MODAL_SIM + ["--temperature-k", "-3", "-o", "r"],
                                        "temperature_k must be ≥ 0"),
    "trimer trajectory a drive on no oscillator": (["trimer", "trajectory", "--drive", "3:1:1"],
                                                   "the ring has oscillators 0 … 2"),
    "map an empty range": (MAP + ["--x-range", "0.3", "0.1", "--y-range", "50", "150", "-o", "M"],
                           "need A < B and C < D"),
    "map a plate flag on the ring": (MAP + ["--x-range", "0.02", "0.3", "--y-range", "50", "150",
                                            "--mesh", "coarse", "-o", "M"],
                                     "describe a plate: use --model modal"),
    "map Q beside a Q map": (["map", "--model", "modal", "--x-range", "0.02", "0.3",
                              "--y-range", "50", "150", "--q-factor", "80", "-o", "M"],
                             "Q is the map's y here"),
    "map a reference outside": (MAP + ["--x-range", "0.02", "0.3", "--y-range", "50", "150",
                                       "--y-reference", "200", "-o", "M"],
                                "--y-reference must lie in --y-range"),
    "map a detuning range too wide": (MAP + ["--y", "detuning", "--x-range", "0.02", "0.3",
                                             "--y-range", "0.2", "1.1", "-o", "M"],
                                      "must lie in (0.5, 1.5)"),
    "map no threshold nor fold in range": (MAP + ["--x-range", "0.001", "0.002", "--y-range",
                                                  "150", "250", "-o", "M"],
                                           "no curve found"),
}


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input(name, tmp_path, cli_here):
    """In this process: the error path is studies.cli.main's, whatever runs it."""
    args, needle = CASES[name]
    _inputs(tmp_path)
    before = {p for p in tmp_path.rglob("*")}
    r = cli_here(*args, cwd=tmp_path)
    assert_one_line_error(r, needle)
    left = {p for p in tmp_path.rglob("*")} - before
    assert not [p for p in left if p.is_file()], left


@pytest.mark.parametrize("name", ["prefix is a directory", "foreign npz as fit trace",
                                  "CSV without header"])
def test_bad_input_as_a_real_process(name, tmp_path):
    """A few cases through ``python -m studies``: the entry point prints the same line."""
    args, needle = CASES[name]
    _inputs(tmp_path)
    assert_one_line_error(run_cli(*args, cwd=tmp_path), needle)


def _subcommands(parser, prefix=""):
    for action in parser._actions:                      # argparse keeps no public list
        if action.__class__.__name__ == "_SubParsersAction":
            for name, sub in action.choices.items():
                nested = list(_subcommands(sub, f"{prefix}{name} "))
                yield from nested or [f"{prefix}{name}"]


def test_every_subcommand_of_the_parser_has_a_bad_input_case():
    """Read from the real parser: a new command without a bad-input case fails here."""
    covered = set()
    for args, _ in CASES.values():
        if args:
            covered.add(" ".join(args[:2]) if args[0] == "trimer" else args[0])
    missing = set(_subcommands(build_parser())) - covered
    assert not missing, sorted(missing)


def test_debug_shows_the_traceback(tmp_path):
    r = run_cli("--debug", "fit", "missing", cwd=tmp_path)
    assert r.returncode == 2 and "Traceback" in r.stderr
    r = run_cli("fit", "missing", cwd=tmp_path, env={"CHIRAL_PLATES_DEBUG": "1"})
    assert r.returncode == 2 and "Traceback" in r.stderr
    assert os.environ.get("CHIRAL_PLATES_DEBUG", "0") == "0"
