"""The command line in this process, for the tests of ``studies`` (the only tests that
import it): bad-input cases without a new interpreter each."""
import contextlib
import io
import os
from dataclasses import dataclass

import pytest


@dataclass
class Completed:
    """What :func:`run_cli_here` saw: the exit code and both streams."""

    returncode: int
    stdout: str
    stderr: str


def run_cli_here(*args, cwd=None) -> Completed:
    """``chiral-plates ARGS`` in this process (``studies.cli.main``), in ``cwd``: the same
    exit code and streams as ``clihelpers.run_cli`` without a new interpreter (~1 s) per
    case. For what only a process shows (``--debug``, the environment, the entry point)
    use ``run_cli``."""
    from studies.cli import main

    out, err, here = io.StringIO(), io.StringIO(), os.getcwd()
    debug = os.environ.pop("CHIRAL_PLATES_DEBUG", None)
    try:
        os.chdir(cwd or here)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main([str(a) for a in args])
            except SystemExit as exc:           # argparse: --help, usage errors
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    finally:
        os.chdir(here)
        if debug is not None:
            os.environ["CHIRAL_PLATES_DEBUG"] = debug
    return Completed(int(code), out.getvalue(), err.getvalue())


@pytest.fixture
def cli_here():
    """:func:`run_cli_here`."""
    return run_cli_here
