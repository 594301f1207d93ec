"""Shared command-line helpers of the tests: run the package under test (``python -m
studies`` from this source tree, never whatever ``chiral-plates`` is on PATH) and check
its output contract."""
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def cli_env(extra=None) -> dict:
    """The environment of a CLI run: this source tree first on the path, no --debug."""
    return {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""),
            "CHIRAL_PLATES_DEBUG": "0", **(extra or {})}


def run_cli(*args, cwd=None, timeout=600, env=None):
    """``chiral-plates ARGS`` of this source tree, as a real process."""
    return subprocess.run([sys.executable, "-m", "studies", *map(str, args)], capture_output=True,
                          text=True, timeout=timeout, env=cli_env(env), cwd=cwd)


def last_json(r) -> dict:
    """The JSON object of a successful ``--json`` run."""
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def assert_one_line_error(r, needle: str = "", code: int = 2):
    """Exit ``code``, one stderr line containing ``needle``, no traceback."""
    assert r.returncode == code, (r.returncode, r.stdout[-500:], r.stderr[-2000:])
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert needle in lines[0], lines[0]
