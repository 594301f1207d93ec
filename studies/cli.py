"""The ``chiral-plates`` command line: a thin entry point over :mod:`studies.commands`.

Every subcommand lives in its own module there. Errors take one path: a user error
(a bad value, a bad or missing file, an output that cannot be written) is one line on
stderr and exit code 2; an internal error is one line and exit code 1; ``--debug`` (or
``CHIRAL_PLATES_DEBUG=1``) shows the traceback instead. With ``--json`` the last line
printed is one JSON object.
"""
from __future__ import annotations

import os
import sys
import traceback

from dynamics.bounds import NotConverged

from .commands import register_all
from .commands.common import Parser, UsageError, apply_device, given_flags

USER_ERRORS = (UsageError, ValueError, OSError, NotConverged)
"""ValueError covers every validation in the packages (bad parameters, GeometryError,
TraceError, RunFileError, OutputLocationError); OSError a file that cannot be read or
written (FileNotFoundError, PermissionError, IsADirectoryError, …); NotConverged an
iterative solver stopped at its bound: no state it reaches at the parameters given."""


def build_parser() -> Parser:
    """The parser of every subcommand."""
    p = Parser(prog="chiral-plates",
               description="Parametrically pumped von Kármán plate trimers and their discrete "
                           "model. Units: µm, µs (frequencies in rad/µs or MHz).")
    p.add_argument("--debug", action="store_true",
                   help="show the traceback of an error (also CHIRAL_PLATES_DEBUG=1)")
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)
    register_all(sub)
    return p


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip()
    if isinstance(exc, OSError) and exc.filename is not None and exc.strerror:
        text = f"{exc.filename}: {exc.strerror}"
    return text.splitlines()[0] if text else type(exc).__name__


def main(argv=None) -> int:
    """Run one command; returns its exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    args.given = given_flags(parser, argv)
    debug = args.debug or os.environ.get("CHIRAL_PLATES_DEBUG", "") not in ("", "0")
    name = f"chiral-plates {args.command}"
    try:
        apply_device(args)
        return args.func(args)
    except KeyboardInterrupt:
        print(f"{name}: interrupted", file=sys.stderr)
        return 130
    except USER_ERRORS as exc:
        if debug:
            traceback.print_exc()
        print(f"{name}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 — the one place internal errors are reported
        if debug:
            traceback.print_exc()
        print(f"{name}: internal error ({type(exc).__name__}): {_one_line(exc)} "
              "(rerun with --debug for the traceback)", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
