"""``chiral-plates steady``, ``continuation`` and ``tongue``: steady states without
transients (docs/steady.md)."""
from __future__ import annotations

import sys
import time
from pathlib import Path

from dynamics.orbits import PARAMETERS
from studies.sweepchecks import TRIMER_FIELDS

from .common import (POSITIVE, LateProgress, UsageError, add_device, add_json, add_modal_plate,
                     add_modes,
                     check_outputs, emit, number)
from .trimer import add_trimer_params, trimer_params

BRANCHES = ("chiral", "non-chiral")


def _odd_harmonic(text: str) -> int:
    h = number(int, lo=1, hi=41)(text)
    if h % 2 == 0:
        import argparse
        raise argparse.ArgumentTypeError(f"harmonics of the response are odd, got {text}")
    return h


def _model_flags(p, with_delta_prime: bool = True):
    """``--model`` and each model's flags in its own group of ``--help``; returns the
    groups (plate, fem) for the command's own flags of those models."""
    p.add_argument("--model", choices=["trimer", "modal", "fem"], required=True,
                   help="trimer: the discrete model; modal: the modal plate model; fem: the "
                        "full plate by harmonic balance")
    add_json(p)
    plate = p.add_argument_group("plate models (--model modal, fem)")
    plate.add_argument("--mesh", default=None,
                       help="coarse, paper (default), fine, or a mesh file")
    add_device(plate)
    add_modes(plate)
    plate.add_argument("--q-factor", type=POSITIVE, default=None, help="Q at ω1 (default 100)")
    if with_delta_prime:
        plate.add_argument("--delta-prime", type=number(lo=0, hi=1, hi_open=True), default=None,
                           help="modulation strength δ′")
    plate.add_argument("--gamma-rad-per-us", type=POSITIVE, default=None,
                       help="pump frequency Γ (default 2ω1)")
    fem = p.add_argument_group("full plate (--model fem)")
    fem.add_argument("--harmonics", type=_odd_harmonic, nargs="+", default=None,
                     help="odd harmonics of Γ/2 kept (default 1 3 5 7 9)")
    add_trimer_params(p.add_argument_group("discrete model (--model trimer)"), with_json=False)
    return plate, fem


def register(sub) -> None:
    """Add ``steady``, ``continuation`` and ``tongue``."""
    s = sub.add_parser("steady", help="periodic steady state and its Floquet stability",
                       description="The chiral (symmetry-reduced shooting over T/6) or "
                                   "non-chiral periodic orbit, found by Newton, and its "
                                   "Floquet multipliers. Trimer: the flags of chiral-plates "
                                   "trimer; modal: --mesh, --delta-prime.")
    _, fem = _model_flags(s)
    s.add_argument("--branch", choices=BRANCHES, default="chiral")
    fem.add_argument("-o", "--output", default=None,
                     help="STATE prefix: one period of centroid traces and the orbit's "
                          "state at t = 0 as a run set (STATE.npz/.csv/.json), which "
                          "simulate --initial-run continues")
    s.set_defaults(func=run_steady)

    c = sub.add_parser("continuation", help="follow a steady-state branch in a parameter",
                       description="Pseudo-arclength continuation of the chiral and/or "
                                   "non-chiral branch, with stability, folds and bifurcations. "
                                   "Trimer: delta-prime is δ, q-factor is ω/ε.")
    plate, fem = _model_flags(c, with_delta_prime=False)
    c.add_argument("--parameter", choices=PARAMETERS, required=True)
    c.add_argument("--from", dest="p_from", type=number(), required=True, help="start value")
    c.add_argument("--to", dest="p_to", type=number(), required=True, help="end value")
    c.add_argument("--start", type=number(), default=None,
                   help="where the branch is first solved (default --from); between --from and "
                        "--to the branch is followed both ways")
    plate.add_argument("--delta-prime", type=number(lo=0, hi=1, hi_open=True), default=0.1,
                       help="δ′ when it is not the parameter (default 0.1)")
    c.add_argument("--branch", choices=BRANCHES + ("both",), default="chiral")
    fem.add_argument("--points", type=number(int, lo=2, hi=200), default=11,
                     help="full-plate points along the modal branch (default 11)")
    fem.add_argument("--floquet-modes", type=number(int, lo=2, hi=400), default=None,
                     help="modes of the Floquet basis of each point (default 80)")
    c.add_argument("--transients", nargs="*", default=[],
                   help="runs (RUN prefixes) whose end states are marked on the plot")
    c.add_argument("-o", "--output", required=True, help="CURVE prefix: CURVE.csv, CURVE.png")
    c.set_defaults(func=run_continuation)

    t = sub.add_parser("tongue", help="the parametric-instability tongue of the zero state",
                       description="Threshold δ′ against the pump detuning Γ/2ω1 (linear "
                                   "Floquet), the discrete model's boundary, and the chiral "
                                   "steady amplitude inside.")
    t.add_argument("--model", choices=["trimer", "modal"], required=True)
    add_json(t)
    t.add_argument("--detuning", type=number(), nargs=3, metavar=("LO", "HI", "N"),
                   default=[0.99, 1.01, 11], help="Γ/2ω1 from LO to HI in N values")
    t.add_argument("--delta-prime", type=number(), nargs=3, metavar=("LO", "HI", "N"),
                   default=[0.01, 0.3, 12], help="δ′ (trimer: δ) from LO to HI in N values")
    plate = add_modal_plate(t)
    add_trimer_params(t.add_argument_group("discrete model (--model trimer)"), with_json=False)
    t.add_argument("-o", "--output", required=True, help="TONGUE prefix: TONGUE.csv, TONGUE.png")
    t.set_defaults(func=run_tongue)


PLATE_FLAGS = ("mesh", "modes", "q_factor", "gamma_rad_per_us", "delta_prime", "harmonics",
               "floquet_modes")
"""The plate models' flags (modal, fem)."""


def _flags_of_the_model(args, plate=PLATE_FLAGS, trimer=TRIMER_FIELDS) -> None:
    """Refuse a flag given for another model than ``--model`` (it would be ignored):
    ``plate`` are the flags the discrete model does not use, ``trimer`` those the plate
    models do not use."""
    given = getattr(args, "given", set())
    unused = plate if args.model == "trimer" else trimer
    wrong = [f for f in unused if f in given]
    if wrong:
        owner = "the plate models (--model modal, fem)" if args.model == "trimer" else \
            "the discrete model (--model trimer)"
        flags = ", ".join("--" + f.replace("_", "-") for f in wrong)
        raise UsageError(f"{flags}: a flag of {owner}, unused by --model {args.model}")


def _no_device(args) -> None:
    """A device describes a plate: the discrete model takes its own flags."""
    if getattr(args, "device", None):
        raise UsageError("--device describes a plate: use --model modal or fem (the discrete "
                         "trimer takes --epsilon, --delta, --k, …)")


def _family(args, parameter: str, branch: str, p0: float):
    """The orbit family (:class:`dynamics.orbits.OrbitFamily`) the arguments name."""
    from fem.modal import modal_model
    from studies.families import modal_family_on

    if args.model == "trimer":
        _no_device(args)
        from reduced.steady import TrimerFamily, non_chiral_start, with_parameter
        params = with_parameter(trimer_params(args), parameter, p0) if parameter else \
            trimer_params(args)
        guess = non_chiral_start(params) if branch == "non-chiral" else None
        return TrimerFamily(params, parameter or "delta-prime", branch, guess)
    delta_prime = p0 if parameter == "delta-prime" else args.delta_prime
    if delta_prime is None:
        raise UsageError("--delta-prime is required for --model modal")
    model = modal_model(args.mesh, delta_prime, args.modes, args.q_factor, args.gamma_rad_per_us,
                        plate=args.plate)
    if parameter and parameter != "delta-prime":
        from fem.steady import with_parameter
        model = with_parameter(model, parameter, p0)
    return modal_family_on(model, branch, parameter or "delta-prime")


def run_steady(args) -> int:
    """One steady state."""
    from studies.families import steady

    _flags_of_the_model(args)
    if args.model == "fem":
        return _run_fem_steady(args)
    if args.harmonics is not None or args.output is not None:
        raise UsageError("--harmonics and --output belong to --model fem")
    t0 = time.perf_counter()
    late = LateProgress(args.json)
    out = steady(_family(args, None, args.branch, 0.0), lambda it, residual, work: late(
        f"Newton {it}: relative residual {residual:.1e} ({work} flow evaluations)"))
    out.update(model=args.model, branch=args.branch, wall_s=time.perf_counter() - t0)
    if args.model == "trimer":
        out["period"] = out.pop("period_us")
    else:
        out.update(mesh=args.mesh, delta_prime=args.delta_prime)
    amp = out["amplitude_nm" if args.model == "modal" else "amplitude"]
    emit(out, args.json, f"{args.branch} steady state: amplitude {amp}, "
                         f"{out['stability']} (max |ρ| = "
                         f"{out['floquet_multipliers_abs'][0]:.6f}), {out['iterations']} Newton "
                         f"iterations, {out['wall_s']:.2f} s")
    return 0


def _run_fem_steady(args) -> int:
    """The full plate's steady state by harmonic balance (docs/steady_fem.md)."""

    from studies.fem_steady import fem_steady, write_orbit_run

    if args.delta_prime is None:
        raise UsageError("--delta-prime is required for --model fem")
    if args.output is not None:
        from runfiles import RunPaths
        RunPaths.from_prefix(args.output).check_writable()

    def progress(it, residual, krylov):
        if not args.json:
            print(f"  Newton {it}: relative residual {residual:.2e} ({krylov} GMRES "
                  "iterations)", file=sys.stderr, flush=True)
    out = fem_steady(args.mesh, args.delta_prime, args.branch, args.harmonics, args.q_factor,
                     args.gamma_rad_per_us, args.modes, progress, plate=args.plate)
    orbit = out.pop("_orbit")
    if args.output is not None:
        out["files"] = write_orbit_run(args.output, orbit, out)
    out.update(model="fem", branch=args.branch, mesh=args.mesh, delta_prime=args.delta_prime)
    emit(out, args.json, f"{args.branch} steady state of the full plate: amplitude "
                         f"{[round(a, 6) for a in out['amplitude_nm']]} nm (modal "
                         f"{[round(a, 6) for a in out['modal_amplitude_nm']]}), "
                         f"{'stable' if out['stable'] else 'unstable'} (max |ρ| = "
                         f"{out['floquet_multipliers_abs'][0]:.6f}), harmonics "
                         f"{out['harmonics']}, {out['iterations']} Newton iterations, "
                         f"residual {out['residual']:.1e}, {out['wall_s']:.1f} s")
    return 0


def _branch_curve(args, branch: str, start: float) -> dict:
    """One branch from ``start`` to both ends (and, for the modal chiral branch in δ′,
    the paper's rule drawn from its δ′ = 0.1 point): run in a worker process each."""
    from dynamics.orbit_branches import continuation_between, continuation_from_threshold
    from dynamics.orbits import BelowThreshold, NoStart
    from studies.families import paper_rule_reference

    late = LateProgress(args.json)
    found = []

    def progress(point):
        found.append(point.parameter)
        late(f"{branch} branch: {len(found)} point{'s' * (len(found) > 1)}, {args.parameter} "
             f"{min(found):.5g} … {max(found):.5g}")
    far = args.p_to if abs(args.p_to - start) >= abs(args.p_from - start) else args.p_from
    try:
        family = _family(args, args.parameter, branch, start)
        curve = continuation_between(family, args.p_from, args.p_to, progress=progress)
    except BelowThreshold:
        # no orbit at the start: the branch is born at the threshold between the start
        # and the far end; a member at that end (above it) scales its first points
        family = _family(args, args.parameter, branch, far)
        late(f"{branch} branch: none at {args.parameter} = {start:g}; switching to the "
             "branch born at the zero state's threshold")
        curve = continuation_from_threshold(family, args.p_from, args.p_to, progress=progress)
    except NoStart as exc:
        if args.start is not None or far == start:
            raise
        # the start's transient ended elsewhere: start at the far end, where a branch
        # born at a fold inside the range (the non-chiral one) may exist, and follow it
        # back through that fold
        late(f"{branch} branch: {exc}; starting at {args.parameter} = {far:g} instead")
        family = _family(args, args.parameter, branch, far)
        curve = continuation_between(family, args.p_from, args.p_to, progress=progress)
    curve["reference"] = None
    if branch == "chiral" and args.model == "modal" and args.parameter == "delta-prime":
        curve["reference"] = paper_rule_reference(family, curve["rows"], start)
    return curve


def _branch_or_failure(args, branch: str, start: float) -> dict:
    """:func:`_branch_curve`, or ``{"failed": reason}`` where the branch cannot start or
    be followed: with ``--branch both`` the other branch is still written."""
    try:
        return _branch_curve(args, branch, start)
    except (ValueError, RuntimeError) as exc:       # UsageError is a ValueError
        return {"failed": (str(exc).strip().splitlines() or [type(exc).__name__])[0]}


def run_continuation(args) -> int:
    """Follow one or both branches (in parallel, one process each); write CURVE.csv and
    CURVE.png."""
    import functools

    from studies.families import follow_branches
    from studies.steadyplots import plot_continuation, transient_marks, write_curve_csv

    _flags_of_the_model(args)
    paths = Path(f"{args.output}.csv"), Path(f"{args.output}.png")
    check_outputs(*paths)
    if args.model == "fem" and args.transients:
        raise UsageError("--transients marks runs on the shooting models' plot; "
                         "--model fem draws the modal branch and its full-plate points")
    marks = transient_marks(args.transients, args.parameter)      # before any work
    start = args.p_from if args.start is None else args.start
    if not min(args.p_from, args.p_to) <= start <= max(args.p_from, args.p_to) or \
            args.p_from == args.p_to:
        raise UsageError("--from and --to must differ and --start lie between them")
    if args.model == "fem":
        return _run_fem_continuation(args, paths, start)
    if args.harmonics is not None:
        raise UsageError("--harmonics belongs to --model fem")
    t0 = time.perf_counter()
    branches = BRANCHES if args.branch == "both" else (args.branch,)
    found = follow_branches(functools.partial(_branch_or_failure, args, start=start), branches)
    curves = {b: c for b, c in found.items() if "failed" not in c}
    missing = {b: c["failed"] for b, c in found.items() if "failed" in c}
    if not curves:                  # nothing to keep: the first reason, as a usage error
        raise UsageError(f"{', '.join(missing)}: {next(iter(missing.values()))}")
    reference = curves.get("chiral", {}).get("reference")
    write_curve_csv(paths[0], curves)
    plot_continuation(paths[1], curves, args.parameter, args.model, marks, reference,
                      (min(args.p_from, args.p_to), max(args.p_from, args.p_to)))
    out = {"files": [str(p) for p in paths], "wall_s": time.perf_counter() - t0,
           "branches": {b: {"points": len(c["rows"]), "folds": c["folds"],
                            "zero_state_at": c["zero_state_at"], "bifurcations": c["bifurcations"],
                            "stop_reason": c["stop_reason"]} for b, c in curves.items()},
           "missing": missing}
    for b, reason in missing.items():   # the branch found is written; say what was not
        print(f"chiral-plates continuation: {b} branch not followed: {reason}", file=sys.stderr)
    emit(out, args.json, "\n".join(
        f"{b}: {len(c['rows'])} points, folds at {[round(f, 5) for f in c['folds']]}"
        + (f", meets the zero state at {c['zero_state_at']:.6g}" if c["zero_state_at"] else "")
        for b, c in curves.items()) + f"\nwrote {paths[0]}, {paths[1]}")
    return 1 if missing else 0


def _run_fem_continuation(args, paths, start) -> int:
    """The full plate's chiral or non-chiral branch in δ′ by harmonic balance, beside the
    modal one."""

    from studies.steadyplots import plot_fem_continuation, write_fem_curve_csv
    from studies.fem_branch import FLOQUET_MODES, fem_continuation

    if args.parameter != "delta-prime" or args.branch == "both":
        raise UsageError("--model fem follows one branch (chiral or non-chiral) in "
                         "delta-prime only")
    if not (0 < min(args.p_from, args.p_to) and max(args.p_from, args.p_to) < 1):
        raise UsageError("--from and --to must lie in (0, 1) for delta-prime")

    done = []

    def progress(row):
        if "failed" not in row:         # the CSV so far: a stopped run keeps its points
            done.append(row)
            write_fem_curve_csv(paths[0], {"rows": done})
        if not args.json and "failed" in row:
            print(f"  stopped after δ′ = {row['after_parameter']:.5f}: {row['failed']}",
                  file=sys.stderr, flush=True)
        elif not args.json:
            print(f"  δ′ = {row['parameter']:.5f}: fundamental {row['fundamental_nm']:.6f} nm, "
                  f"{100 * row['curve_distance']:.3f} % from the modal curve, "
                  f"{'stable' if row['stable'] else 'unstable'}, {row['wall_s']:.0f} s",
                  file=sys.stderr, flush=True)
    result = fem_continuation(args.mesh, args.p_from, args.p_to, start, args.points,
                              args.harmonics, args.modes, progress,
                              args.floquet_modes or FLOQUET_MODES, plate=args.plate,
                              branch=args.branch, q_factor=args.q_factor)
    write_fem_curve_csv(paths[0], result)
    plot_fem_continuation(paths[1], result, args.mesh)
    rows = result["rows"]           # never empty: fem_continuation raises when it cannot start
    worst = max(r["curve_distance"] for r in rows)
    differ = [r["parameter"] for r in rows if r["stable"] != r["modal_stable"]]
    out = {"files": [str(p) for p in paths], "wall_s": result["wall_s"], "model": "fem",
           "mesh": args.mesh, "harmonics": result["harmonics"], "points": len(rows),
           "modal_modes": result["modal_modes"], "floquet_modes": result["floquet_modes"],
           "folds": result["folds"],
           "fem_folds": result["fem_folds"], "max_curve_distance": worst,
           "failed": result["failed"],
           "stability_differs_at": differ, "rows": rows}
    emit(out, args.json, f"{len(rows)} full-plate points, within {100 * worst:.3f} % of the "
                         f"modal curve; stability differs at δ′ = {differ or 'none'}"
                         f"\nwrote {paths[0]}, {paths[1]}")
    return 0


def run_tongue(args) -> int:
    """The tongue of the zero state; write TONGUE.csv and TONGUE.png."""
    import numpy as np

    from studies.steadyplots import plot_tongue, write_tongue_csv
    from studies.tongues import ModalTongue, TrimerTongue, threshold_at, tongue

    # the tongue sweeps Γ/2ω1 and δ′ (the trimer's δ) itself; --delta-prime is its grid
    _flags_of_the_model(args, plate=("mesh", "modes"), trimer=TRIMER_FIELDS)
    swept = [f for f in ("delta", "gamma") if f in getattr(args, "given", set())]
    if args.model == "trimer" and swept:
        raise UsageError(f"{', '.join('--' + f for f in swept)}: the tongue sweeps δ and γ "
                         "itself (--delta-prime LO HI N, --detuning LO HI N)")
    paths = Path(f"{args.output}.csv"), Path(f"{args.output}.png")
    check_outputs(*paths)
    if args.model == "trimer":
        _no_device(args)
    for name, (lo, hi, n), (a, b) in (("detuning", args.detuning, (0.5, 1.5)),
                                      ("delta-prime", args.delta_prime, (0.0, 1.0))):
        if not (a <= lo < hi < b and n == int(n) and 2 <= n <= 200):
            raise UsageError(f"--{name} LO HI N needs {a} ≤ LO < HI < {b} and a whole N in "
                             "[2, 200]")
    det = np.linspace(args.detuning[0], args.detuning[1], int(args.detuning[2]))
    dps = np.linspace(args.delta_prime[0], args.delta_prime[1], int(args.delta_prime[2]))
    side = TrimerTongue(trimer_params(args)) if args.model == "trimer" else \
        ModalTongue(args.mesh, args.modes, plate=args.plate)
    result = tongue(side, det, dps)
    write_tongue_csv(paths[0], result)
    plot_tongue(paths[1], result, args.model)
    at_resonance = threshold_at(result["rows"], 1.0)
    out = {"files": [str(p) for p in paths], "wall_s": result["wall_s"],
           "threshold_at_resonance": at_resonance,
           "rows": [{k: r[k] for k in ("detuning", "threshold_delta_prime",
                                       "discrete_threshold_delta_prime")} for r in result["rows"]]}
    emit(out, args.json, f"threshold at Γ/2ω1 = 1: {at_resonance}"
                         f"\nwrote {paths[0]}, {paths[1]}")
    return 0
