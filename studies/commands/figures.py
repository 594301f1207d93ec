"""``chiral-plates figures``: the paper's discrete-model figures as PNGs."""
from __future__ import annotations

import time
from pathlib import Path

from .common import UsageError, check_outputs, emit


def register(sub) -> None:
    """Add the ``figures`` parser."""
    f = sub.add_parser("figures", help="the paper's discrete-model figures as PNGs",
                       description="Compute and plot the discrete-model figures of the paper.")
    f.add_argument("names", nargs="*", help="figure names (default: all)")
    f.add_argument("-o", "--output", default="figures", help="output folder")
    f.add_argument("--quick", action="store_true", help="fewer points, shorter runs")
    f.add_argument("--json", action="store_true", help="print one JSON line last")
    f.set_defaults(func=run)


def run(args) -> int:
    """Compute and write each figure."""
    from studies.figures import FIGURES, make_figure

    names = args.names or list(FIGURES)
    for n in names:
        if n not in FIGURES:
            raise UsageError(f"unknown figure '{n}' (one of {', '.join(FIGURES)})")
    out_dir = Path(args.output)
    check_outputs(folders=[out_dir])
    files = []
    for n in names:
        t0 = time.perf_counter()
        path, _ = make_figure(n, out_dir / f"{n}.png", quick=args.quick)
        files.append(str(path))
        if not args.json:
            print(f"wrote {path} ({time.perf_counter() - t0:.1f} s)", flush=True)
    if args.json:
        emit({"files": files}, True, "")
    return 0
