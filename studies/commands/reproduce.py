"""``chiral-plates reproduce``: the paper's continuum workflow as one command
(:mod:`studies.reproduce`), with a report against the paper's numbers."""
from __future__ import annotations

import json
import sys

from .common import UsageError, add_device, add_json, add_modes, check_outputs, emit, number


def register(sub) -> None:
    """Add the ``reproduce`` parser."""
    r = sub.add_parser("reproduce", help="the paper's workflow end to end, with a report",
                       description="Eigen study, δ′ = 0.1 run, fit, prediction of the δ′ = 0.2 "
                                   "chiral amplitude, δ′ = 0.2 runs from two starts, and a "
                                   "report against the paper (OUT/report.md, report.json). "
                                   "Every stage is cached under OUT/stages by its inputs.")
    r.add_argument("--model", choices=["modal", "fem"], default="modal",
                   help="34-mode modal model (default, minutes) or the full plate (hours)")
    r.add_argument("--mesh", default=None, help="coarse, paper, fine, or a mesh file "
                                                "(default paper; --quick: coarse)")
    add_modes(r)
    add_device(r, defaults={})
    r.add_argument("--quick", action="store_true",
                   help="the coarse mesh: the whole workflow in about a minute")
    r.add_argument("-o", "--output", default="paper-report", help="OUT folder (default paper-report)")
    add_json(r)
    r.set_defaults(func=run)


def run(args) -> int:
    """Run (or read back) every stage and write the report."""
    from dataclasses import replace

    from studies.report import assemble, write_report
    from studies.reproduce import Settings, reproduce

    s = Settings.quick() if args.quick else Settings()
    s = replace(s, model=args.model)
    if args.device:
        keep = {k: v for k, v in {**args.device_fields, **args.plate}.items()
                if k not in ("mesh", "delta_prime")}
        if keep.get("gamma_rad_per_us") is not None or keep.get("detuning") not in (None, 1.0):
            # the fit and the predictions are the discrete model's at resonance, γ = 2ω
            raise UsageError(f"{args.device}: [pump] off 2ω1 (gamma_rad_per_us or detuning): "
                             "reproduce is the paper's resonant workflow; steady, continuation "
                             "and simulate take a detuned pump")
        s = replace(s, device=keep, mesh=args.mesh)   # the device's mesh unless --mesh
    elif args.mesh:
        s = replace(s, mesh=args.mesh)
    if args.modes:
        s = replace(s, modes=args.modes)
    if not str(args.output).strip():
        raise UsageError("-o: the output folder is empty")
    check_outputs(folders=[args.output])
    from meshes import load_mesh

    load_mesh(s.mesh)                  # a bad mesh is refused before any stage starts
    say = (lambda msg: print(f"[reproduce] {msg}", file=sys.stderr, flush=True))
    report = assemble(s, reproduce(s, args.output, progress=say))
    files = write_report(report, args.output)
    payload = json.loads(files[0].read_text())     # report.json, as written
    rs, ref = report["R_star_nm"], report["prediction_reference"]
    human = ["R* (nm): " + ", ".join(f"{k} {v:.4f} ({report['end_state'][k]})" for k, v in rs.items()),
             "predicted R*(0.2) (nm): " + ", ".join(
                 f"{k} —" if v is None else
                 f"{k} {v:.4f} ({100 * report['prediction_error_rel'][k]:+.2f} %)" if ref else
                 f"{k} {v:.4f}" for k, v in report[report["predicted_key"]].items()),
             f"report: {files[1]} ({report['wall_s']:.0f} s)"]
    emit(payload, args.json, "\n".join(human))
    return 0
