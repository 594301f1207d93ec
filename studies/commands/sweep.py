"""``chiral-plates sweep`` and ``sweep-plot``: many cases on Dask (:mod:`sweeps`), one
tidy table, and its picture."""
from __future__ import annotations

import shutil
import sys
from pathlib import Path

from .common import UsageError, add_json, check_outputs, emit, number


def register(sub) -> None:
    """Add the ``sweep`` and ``sweep-plot`` parsers."""
    s = sub.add_parser("sweep", help="a grid, list or random sample of cases on Dask",
                       description="Run every case of SPEC.toml (kinds: trimer, trimer-basin, "
                                   "simulate, steady, threshold) on a Dask LocalCluster sized "
                                   "to this machine, or on a running scheduler. OUT/table.csv "
                                   "(one row per case), OUT/cases/<key>/, OUT/plot.png when "
                                   "the spec has [plot]. A re-run computes only what is missing.")
    s.add_argument("spec", help="SPEC.toml (see docs/sweeps.md and examples/)")
    s.add_argument("-o", "--output", default=None, help="OUT folder (default: the spec's name)")
    s.add_argument("--scheduler", help="tcp://HOST:PORT of a running Dask scheduler")
    s.add_argument("--workers", type=number(int, lo=1, hi=1024), default=None,
                   help="LocalCluster workers (default: the cores; one thread each)")
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    add_json(s)
    s.set_defaults(func=run)
    p = sub.add_parser("sweep-plot", help="draw a sweep's table as its spec's [plot] says")
    p.add_argument("out", help="OUT folder of chiral-plates sweep")
    p.add_argument("--png", help="picture (default OUT/plot.png)")
    add_json(p)
    p.set_defaults(func=run_plot)


def _plot(out: Path, spec, png=None) -> tuple[str | None, dict]:
    from studies.sweepplots import check_plot, plot_table
    from sweeps.table import read_table

    if not spec.plot:
        return None, {}
    check_plot(spec.plot, spec.expand())
    png = Path(png) if png else out / "plot.png"
    return str(png), plot_table(read_table(out / "table.csv"), spec.plot, png)


def _check_address(address: str) -> None:
    """A scheduler address [SCHEME://]HOST:PORT (HOST may be a bracketed IPv6 address) with
    a port in 1–65535, or a one-line error."""
    import re

    m = re.fullmatch(r"(?:[a-z][a-z0-9+]*://)?(?:\[[^\]\s]+\]|[^\s/:\[\]]+):(\d+)", address)
    if m is None or not 1 <= int(m.group(1)) <= 65535:
        raise UsageError(f"--scheduler {address!r}: expected tcp://HOST:PORT with a port "
                         "in 1–65535")


def run(args) -> int:
    """Run the sweep, write the table (and the picture)."""
    from runfiles import FolderLock
    from studies.sweepcases import RUNNERS
    from studies.sweepchecks import check_case
    from sweeps import load_spec, run_sweep

    spec = load_spec(args.spec, kinds=list(RUNNERS))
    cases = spec.expand()
    for i, case in enumerate(cases):   # the whole spec, before any cluster starts
        try:
            check_case(spec.kind, case)
        except (ValueError, TypeError, OSError) as exc:
            raise UsageError(f"{args.spec}: case {i}: {str(exc).splitlines()[0]}") from None
    if spec.plot:
        from studies.sweepcases import RESULTS
        from studies.sweepplots import check_plot
        try:
            check_plot(spec.plot, cases, RESULTS[spec.kind])
        except ValueError as exc:
            raise UsageError(f"{args.spec}: {exc}") from None
    if args.output is not None and not str(args.output).strip():
        raise UsageError("-o: the output folder is empty")
    out = Path(args.output or Path(args.spec).with_suffix(""))
    if args.scheduler and args.workers:
        raise UsageError("--workers sizes the local cluster; a --scheduler has its own workers")
    if args.scheduler is not None:
        _check_address(args.scheduler)
    check_outputs(folders=[out])
    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    with FolderLock(out):              # a second sweep on this OUT is refused, not interleaved
        if Path(args.spec).resolve() != (out / "spec.toml").resolve():
            shutil.copyfile(args.spec, out / "spec.toml")
        try:
            result = run_sweep(spec, RUNNERS[spec.kind], out, args.scheduler, args.workers,
                               progress=not (args.quiet or args.json))
        except OSError as exc:             # no scheduler at that address
            if created:                    # nothing ran: leave no OUT behind
                shutil.rmtree(out, ignore_errors=True)
            raise UsageError(f"--scheduler {args.scheduler}: {exc}") from None
    png, summary = _plot(out, spec)
    payload = {"cases": len(result.rows), "computed": result.computed, "reused": result.reused,
               "failed": result.failed, "files": result.files + ([png] if png else []),
               "summary": summary, "wall_s": result.wall_s}
    errors = [f"case {r['case']}: {r['error']}" for r in result.rows if r["status"] == "error"]
    for e in errors[:5]:
        print(f"chiral-plates sweep: {e}", file=sys.stderr)
    emit(payload, args.json, f"{len(result.rows)} cases ({result.computed} computed, "
                             f"{result.reused} reused, {result.failed} failed) in "
                             f"{result.wall_s:.1f} s: {out / 'table.csv'}"
                             + (f", {png}" if png else ""))
    return 0 if not result.failed else 1


def run_plot(args) -> int:
    """Redraw OUT/plot.png from OUT/table.csv and OUT/spec.toml."""
    from sweeps import load_spec

    out = Path(args.out)
    if not (out / "table.csv").is_file() or not (out / "spec.toml").is_file():
        raise UsageError(f"{out} is not a sweep folder (no table.csv and spec.toml)")
    spec = load_spec(out / "spec.toml")
    if not spec.plot:
        raise UsageError(f"{out / 'spec.toml'} has no [plot] section")
    check_outputs(args.png)
    png, summary = _plot(out, spec, args.png)
    emit({"files": [png], "summary": summary}, args.json, f"wrote {png}")
    return 0
