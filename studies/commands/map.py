"""``chiral-plates map``: where each set of steady states is stable over two parameters
(docs/maps.md)."""
from __future__ import annotations

import shutil
import time
from pathlib import Path

from .common import POSITIVE, LateProgress, UsageError, add_json, add_modal_plate, \
    check_outputs, emit, number
from .trimer import add_trimer_params, trimer_params

PAPER_POINTS = ((0.1, 100.0), (0.2, 100.0))
"""The paper's two runs (δ′ = 0.1 and 0.2 at Q = 100), marked on a (δ′, Q) map."""


def register(sub) -> None:
    """Add ``map``."""
    m = sub.add_parser("map", help="two-parameter map: threshold and fold curves, regions by "
                                   "their stable states",
                       description="The zero state's threshold, the chiral branch's folds and "
                                   "the non-chiral branch's fold, found on the branches at the "
                                   "reference y and followed in y (minimally augmented "
                                   "shooting); the regions between them labelled by their "
                                   "stable states; the labels checked by transients from "
                                   "three starts at 12+ points (one Dask sweep, beside the curves).")
    m.add_argument("--model", choices=["trimer", "modal"], required=True)
    add_json(m)
    m.add_argument("--x", choices=["delta-prime"], default="delta-prime",
                   help="the first parameter (δ′; the trimer's δ)")
    m.add_argument("--y", choices=["q-factor", "detuning"], default="q-factor",
                   help="the second parameter: Q or Γ/2ω1")
    m.add_argument("--x-range", type=number(lo=0, hi=1, hi_open=True), nargs=2,
                   required=True, metavar=("A", "B"))
    m.add_argument("--y-range", type=POSITIVE, nargs=2, required=True, metavar=("C", "D"))
    m.add_argument("--y-reference", type=POSITIVE, default=None,
                   help="y of the one-parameter branches the curves start from (default: the "
                        "device's Q, or the middle of --y-range; a detuning map's top)")
    m.add_argument("--workers", type=number(int, lo=1, hi=64), default=None,
                   help="Dask workers of the sample transients (default: the cores)")
    plate = add_modal_plate(m)
    plate.add_argument("--q-factor", type=POSITIVE, default=None,
                       help="Q when it is not the map's y (default 100)")
    plate.add_argument("--duration-us", type=POSITIVE, default=40.0,
                       help="each sample transient's length (default 40 µs)")
    tri = m.add_argument_group("discrete model (--model trimer)")
    add_trimer_params(tri, with_json=False)
    tri.add_argument("--duration", type=POSITIVE, default=20000.0,
                     help="each sample transient's length in 1/ω0 (default 20000)")
    m.add_argument("-o", "--output", required=True, help="MAP prefix: MAP.csv, MAP.png, "
                                                         "MAP.json, MAP-samples/")
    m.set_defaults(func=run_map)


def _check(args) -> float:
    """Refuse what the map cannot do, before any work; returns the reference y."""
    (x0, x1), (y0, y1) = args.x_range, args.y_range
    if not (x0 < x1 and y0 < y1):
        raise UsageError("--x-range A B and --y-range C D need A < B and C < D")
    if args.y == "detuning" and not (0.5 < y0 and y1 < 1.5):
        raise UsageError("--y-range of the detuning Γ/2ω1 must lie in (0.5, 1.5)")
    given = getattr(args, "given", set())
    if args.model == "trimer" and (getattr(args, "device", None) or "mesh" in given):
        raise UsageError("--device and --mesh describe a plate: use --model modal")
    if args.y == "q-factor" and "q_factor" in given:
        raise UsageError("--q-factor: Q is the map's y here (--y-range)")
    ref = args.y_reference
    if ref is None:
        if args.model == "trimer":
            from reduced.steady import parameter_value
            own = parameter_value(trimer_params(args), args.y)
        else:
            own = args.q_factor or 100.0
        # a detuning map starts from its top: above resonance a hardening plate's branch
        # is born subcritically, and the fold it turns at is followed down to the tongue's
        # tip (from resonance that fold is not seen)
        ref = y1 if args.y == "detuning" else own if y0 <= own <= y1 else 0.5 * (y0 + y1)
    if not y0 <= ref <= y1:
        raise UsageError("--y-reference must lie in --y-range")
    return float(ref)


def run_map(args) -> int:
    """Curves, regions, samples; write MAP.csv, MAP.png, MAP.json."""
    import json

    from threadpoolctl import threadpool_limits

    from studies.mapflow import (GRID, Background, ModalFamilies, TrimerFamilies,
                                 check_samples, sample_points, sample_spec, starts_of,
                                 state_map)
    from studies.mapplots import plot_map, write_map_csv
    from studies.sweepcases import RUNNERS
    from sweeps import run_sweep

    t0 = time.perf_counter()
    ref = _check(args)
    paths = [Path(f"{args.output}.{ext}") for ext in ("csv", "png", "json")]
    check_outputs(*paths, folders=[f"{args.output}-samples"])
    late = LateProgress(args.json, after_s=5.0, every_s=0.0)
    base = trimer_params(args) if args.model == "trimer" else None
    family_of = ModalFamilies(args, args.y, ref) if args.model == "modal" else \
        TrimerFamilies(base, args.y, ref)
    marks = () if args.model == "trimer" else \
        PAPER_POINTS if args.y == "q-factor" else ((0.1, 1.0), (0.2, 1.0))
    points = sample_points(args.x_range, args.y_range, marks, GRID[args.model])
    spec = sample_spec(args.model, args, args.y, points, base)
    late(f"{len(spec.cases)} sample transients ({len(points)} points × "
         f"{len(starts_of(args.model))} starts), beside the curves")
    folder = Path(f"{args.output}-samples")
    fresh = not folder.exists()
    # the samples do not depend on the curves: their sweep runs while the curves are followed
    sweep = Background(run_sweep, spec, RUNNERS[spec.kind], folder, None, args.workers,
                       progress=False)
    try:
        # one BLAS thread for the curves while the sweep's workers hold the cores: a second
        # thread only waits for a core there, and slows the workers too (docs/maps.md,
        # benchmarks/blas_threads.py)
        with threadpool_limits(limits=1):
            m, grid = state_map(family_of, args.y, args.x_range, args.y_range, late)
        if not m.curves:
            raise UsageError(f"no curve found at {args.y} = {ref:g}: {m.missing}")
    except BaseException as exc:
        sweep.cancel()
        if isinstance(exc, UsageError) and fresh:     # bad input leaves no files behind
            shutil.rmtree(folder, ignore_errors=True)
        raise       # otherwise the committed samples stay for a re-run to reuse
    labels = [m.label(x, y) for x, y in points]
    samples = check_samples(sweep.result().rows, points, labels, len(starts_of(args.model)))
    write_map_csv(paths[0], m.curves, args.x, args.y)
    plot_map(paths[1], grid, m.curves, samples, marks, args.x, args.y,
             f"{args.model} model: stable states over ({args.x}, {args.y})")
    out = {"model": args.model, "x": args.x, "y": args.y, "x_range": list(args.x_range),
           "y_range": list(args.y_range), "y_reference": ref,
           **{name: c["points"] for name, c in m.curves.items()},
           "curves": {name: {"points": len(c["points"]), "stop_reason": c["stop_reason"],
                             "wall_s": c["wall_s"]} for name, c in m.curves.items()},
           "regions": grid["regions"], "samples": samples,
           "samples_agree": sum(s["agrees"] is True for s in samples),
           "samples_disagree": sum(s["agrees"] is False for s in samples),
           "missing": m.missing, "unfollowed_bifurcations": m.unfollowed(),
           "bifurcations": {b: br["bifurcations"] for b, br in m.branches.items()},
           "folds_at_reference": {b: br["folds"] for b, br in m.branches.items()},
           "files": [str(p) for p in paths] + [f"{args.output}-samples"],
           "wall_s": time.perf_counter() - t0}
    Path(paths[2]).write_text(json.dumps(out, indent=1))
    emit(out, args.json, "\n".join(f"{r['label']}: {100 * r['area_fraction']:.1f} % of the "
                                   f"map, e.g. at {r['at']}" for r in grid["regions"])
         + f"\nsamples: {out['samples_agree']} agree, {out['samples_disagree']} disagree"
         + f"\nwrote {', '.join(out['files'])}")
    return 0
