"""Crashes and concurrency with real processes: kill -9 while stepping and while writing a
checkpoint, then --resume; two writers of one prefix. No finished work is lost and no
stray file is left."""
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from clihelpers import assert_one_line_error, cli_env, last_json, run_cli

RUN = ["simulate", "--mesh", "coarse", "--delta-prime", "0.1", "--duration-us", "1.0",
       "--steps-per-period", "40", "--prewarp-modes", "6", "--initial", "ccw",
       "--initial-amplitude-nm", "1", "--checkpoint-interval-us", "0.1", "--quiet"]


def _start(prefix, env=None):
    return subprocess.Popen([sys.executable, "-m", "studies", *RUN, "-o", str(prefix)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=cli_env(env))


def _wait_for(path, proc, timeout=300):
    t0 = time.monotonic()
    while not path.exists():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - t0 < timeout
        time.sleep(0.05)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted run."""
    d = tmp_path_factory.mktemp("reference")
    last_json(run_cli(*RUN, "-o", d / "full", "--json"))
    with np.load(d / "full.npz") as f:
        return f["time_us"], f["w_nm"]


def _assert_same_run_and_tidy(folder, prefix, reference):
    with np.load(folder / f"{prefix}.npz") as f:
        assert np.array_equal(f["time_us"], reference[0])
        assert np.abs(f["w_nm"] - reference[1]).max() < 1e-12
    assert sorted(p.name for p in folder.iterdir()) == [f"{prefix}.{s}" for s in ("csv", "json", "npz")]


@pytest.mark.slow
def test_kill_while_stepping_then_resume(tmp_path, reference):
    proc = _start(tmp_path / "cut")
    _wait_for(tmp_path / "cut.ckpt.npz", proc)
    time.sleep(0.3)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (tmp_path / "cut.json").exists()
    out = last_json(run_cli(*RUN, "-o", tmp_path / "cut", "--resume", "--json"))
    assert out["status"] == "completed"
    _assert_same_run_and_tidy(tmp_path, "cut", reference)


@pytest.mark.slow
def test_kill_while_writing_a_checkpoint_then_resume(tmp_path, reference):
    """Killed between writing its 2nd checkpoint and renaming it: the 1st survives intact,
    the half-made one is a hidden temporary file that the resumed run clears."""
    proc = _start(tmp_path / "cut", {"CHIRAL_PLATES_FAULT": "kill-before-rename:.ckpt.npz:2"})
    assert proc.wait(timeout=600) == -signal.SIGKILL
    assert list(tmp_path.glob(".cut.ckpt.npz.*.tmp.npz"))        # the interrupted write
    last_json(run_cli(*RUN, "-o", tmp_path / "cut", "--resume", "--json"))
    _assert_same_run_and_tidy(tmp_path, "cut", reference)


def test_a_second_writer_of_the_same_prefix_is_refused(tmp_path):
    first = _start(tmp_path / "run")
    try:
        _wait_for(tmp_path / "run.lock", first)
        r = run_cli(*RUN, "-o", tmp_path / "run")
        assert_one_line_error(r, f"another run (pid {first.pid}) is writing")
    finally:
        first.kill()
        first.wait()


@pytest.mark.slow
def test_resume_without_a_checkpoint_says_so_and_a_finished_run_is_kept(tmp_path):
    short = [("0.05" if a == "1.0" else a) for a in RUN]
    r = run_cli(*short, "-o", tmp_path / "run", "--resume", "--json")
    assert r.returncode == 0 and "no checkpoint" in r.stderr and "starting from t = 0" in r.stderr
    finished = (tmp_path / "run.npz").read_bytes()
    assert_one_line_error(run_cli(*short, "-o", tmp_path / "run", "--resume"), "finished run")
    assert (tmp_path / "run.npz").read_bytes() == finished
