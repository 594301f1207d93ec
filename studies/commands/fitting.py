"""``chiral-plates fit`` and ``predict``: discrete-model parameters from centroid traces,
and the steady amplitude they predict for another δ′ (app:comsolfit)."""
from __future__ import annotations

import time

from .common import POSITIVE, UsageError, add_json, check_outputs, emit, number

WINDOWS = ("growth", "ringdown", "converged")
RATIOS = ("delta", "alpha", "epsilon", "omega")
NO_PLATE = ("--model extended needs a run file whose configuration names its mesh and δ′ "
            "(a CSV carries neither)")


def register(sub) -> None:
    """Add the ``fit`` and ``predict`` parsers."""
    ft = sub.add_parser("fit", help="fit the discrete trimer to centroid traces (app:comsolfit)",
                        description="Extract alpha, delta, epsilon (and omega) of the discrete "
                                    "model from three centroid traces: the paper's windowed "
                                    "fits and a global fit of three coupled oscillators.")
    ft.add_argument("traces", help="RUN (the -o prefix of chiral-plates simulate, or its "
                                   ".npz/.json) or a CSV with header time_us,w0_nm,w1_nm,w2_nm")
    ft.add_argument("--omega0-rad-per-us", type=POSITIVE, help="ω0 (when the file has no metadata)")
    ft.add_argument("--omega1-rad-per-us", type=POSITIVE, help="ω1 (when the file has no metadata)")
    ft.add_argument("--time-unit", default=None, choices=["us", "ns", "ms", "s"],
                    help="CSV time unit when its header names none (default us)")
    ft.add_argument("--length-unit", default=None, choices=["nm", "pm", "um", "mm", "m"],
                    help="CSV length unit when its header names none (default nm)")
    for name in WINDOWS:
        ft.add_argument(f"--{name}-window", type=number(), nargs=2, metavar=("T0_US", "T1_US"),
                        help=f"override the automatic {name} window (µs)")
    ft.add_argument("--no-global", action="store_true", help="only the paper's windowed fits")
    ft.add_argument("--model", choices=["trimer", "extended"], default="trimer",
                    help="extended: also record the plate's A1 singlets near 3ω1 a priori "
                         "(from the run's mesh; reduced/extended.py) for predict")
    ft.add_argument("--allow-non-chiral", action="store_true",
                    help="fit a run that does not end in a settled chiral state (the discrete "
                         "model describes one); FIT.json records it under run_state")
    ft.add_argument("--plot", help="write a PNG of traces, envelope, windows and fits")
    ft.add_argument("-o", "--output", help="write the fit as JSON (input of predict)")
    add_json(ft)
    ft.set_defaults(func=run_fit)

    pr = sub.add_parser("predict", help="predict a new steady amplitude from a fit (eq:newFEMfp)",
                        description="Scale the fitted discrete parameters by the ratios of new "
                                    "to old simulation parameters and predict R*. The old δ′ "
                                    "is the fitted run's own unless given.")
    pr.add_argument("fit", help="FIT.json written by chiral-plates fit -o")
    for name in RATIOS:
        pr.add_argument(f"--{name}-prime-from", type=POSITIVE,
                        help=f"old simulation {name}′" + (" (default: the fitted run's)"
                                                          if name == "delta" else ""))
        pr.add_argument(f"--{name}-prime-to", type=number(lo=0), help=f"new simulation {name}′")
    pr.add_argument("--use", choices=["global", "windowed"], default="global",
                    help="which fitted parameters to scale (default: the global fit)")
    add_json(pr)
    pr.set_defaults(func=run_predict)


def run_fit(args) -> int:
    """Fit the traces; write FIT.json and the picture where asked."""
    from fitting import fit_traces, load_traces
    from runfiles.fitfile import save_fit

    check_outputs(args.output, args.plot)
    traces = load_traces(args.traces, args.time_unit, args.length_unit)
    traces = traces.with_frequencies(args.omega0_rad_per_us, args.omega1_rad_per_us)
    windows = {name: tuple(getattr(args, f"{name}_window")) for name in WINDOWS
               if getattr(args, f"{name}_window")}
    for name, (a, b) in windows.items():
        if not a < b:
            raise UsageError(f"--{name}-window T0 T1 needs T0 < T1 (got {a} {b})")
    if args.model == "extended" and args.no_global:
        raise UsageError("--model extended is a global fit: drop --no-global")
    if args.model == "extended" and not traces.config:
        raise UsageError(NO_PLATE)
    state = traces.end_state()
    if state["state"] != "chiral" and not args.allow_non_chiral:
        raise UsageError(f"{args.traces} ends {state['state']} ({state['reason']}): the discrete "
                         "model describes a settled chiral state; --allow-non-chiral fits anyway")
    t0 = time.perf_counter()
    extended = _apriori_singlets(traces) if args.model == "extended" else None
    result = fit_traces(traces, windows, global_fit=not args.no_global,
                        **({"internal_resonance": extended["internal_resonance"],
                            "delta_prime": extended["delta_prime"]} if extended else {}))
    out = result.to_dict()
    out["model"] = args.model
    out["run_state"] = {"state": state["state"], "reason": state["reason"],
                        "direction": state["direction"],
                        "delta_phi_max_rad": state["delta_phi_max_rad"],
                        "allowed_by": "--allow-non-chiral" if state["state"] != "chiral" else None}
    if extended:
        out["extended"] = extended
    out["wall_s"] = time.perf_counter() - t0
    files = []
    if args.plot:
        from fitting.plot import plot_fit
        files.append(str(plot_fit(result, traces, args.plot)))
    if args.output:
        save_fit(args.output, out)
        files.append(args.output)
    out["files"] = files
    lines = [f"R* = {result.R_star_nm:.6g} nm, omega = {result.omega:.7f}"
             + ("" if state["state"] == "chiral" else
                f"  [the run ends {state['state']}: fitted with --allow-non-chiral]"),
             "windows (us): " + ", ".join(f"{k} {v[0]:.3f}-{v[1]:.3f}"
                                          for k, v in result.windows_us.to_dict().items()),
             f"windowed (paper): alpha {out['alpha']:.6g}  delta {out['delta']:.6g}  "
             f"epsilon {out['epsilon']:.6g}"]
    for key in ("global", "global_reduced", "global_extended"):
        if key in out:
            g = out[key]
            lines.append(f"{key:16s}: " + "  ".join(
                f"{n} {g[n]['value']:.6g} ± {g[n]['stderr']:.2g}" for n in ("alpha", "delta", "epsilon"))
                + f"   [{g['model']}]")
    lines += [f"wrote {f}" for f in files]
    emit(out, args.json, "\n".join(lines))
    return 0


def _apriori_singlets(traces) -> dict:
    """The run's A1 singlets near 3ω1 from its mesh and prestress (modal-parameters)."""
    from reduction.parameters import run_internal_resonance

    found = run_internal_resonance(traces.source) if traces.config else None
    if found is None:
        raise UsageError(NO_PLATE)
    return found


def _ratios(args, fit) -> dict:
    from runfiles.fitfile import source_config

    ratios = {}
    for name in RATIOS:
        a, b = getattr(args, f"{name}_prime_from"), getattr(args, f"{name}_prime_to")
        if name == "delta" and a is None and b is not None:
            a = (source_config(fit) or {}).get("delta_prime")
            if a is None:
                raise UsageError(f"{args.fit} does not say the fitted run's δ′: give "
                                 "--delta-prime-from")
        if (a is None) != (b is None):
            raise UsageError(f"give both --{name}-prime-from and --{name}-prime-to")
        if a is not None:
            if not (a > 0 and b > 0):
                raise UsageError(
                    f"δ′ must be positive on both sides (the fitted run's δ′ = {a:g}: a run "
                    "without the pump has no δ′ to scale)" if name == "delta" else
                    f"--{name}-prime-from and --{name}-prime-to must be positive")
            if name == "delta" and not (a < 1 and b < 1):
                raise UsageError("δ′ must lie below 1 (at δ′ ≥ 1 the prestress of a region "
                                 "reaches zero or goes negative)")
            ratios[name] = b / a
    if not ratios:
        raise UsageError("nothing changes: give e.g. --delta-prime-to 0.2")
    return ratios


def run_predict(args) -> int:
    """The paper's rule (eq:newFEMfp) on the fitted parameters."""
    from fitting import predict_steady_amplitude
    from fitting.predict import fit_parameters
    from runfiles.fitfile import load_fit

    fit = load_fit(args.fit)
    if args.use == "global" and "global" not in fit:
        raise UsageError(f"{args.fit} has no global fit (refit without --no-global or use "
                         "--use windowed)")
    params = fit_parameters(fit, args.use)
    ratios = _ratios(args, fit)
    out = predict_steady_amplitude(fit["R_star_nm"], params, ratios)
    out.update(ratios=ratios, R_star0_nm=fit["R_star_nm"], fit_used=args.use, model="trimer",
               R_star_nm_paper_rule=out["R_star_nm"])
    if fit.get("model") == "extended" and args.use == "windowed":
        # the extended prediction scales the global fit: with --use windowed it is not
        # what was asked for, so the windowed rule answers and the extended one is named
        out["missing"] = {"extended": "the extended prediction scales the global fit "
                                      "(--use global)"}
    elif fit.get("model") == "extended":
        if set(ratios) != {"delta"}:
            raise UsageError("the extended model predicts a change of δ′ only")
        from reduction.prediction import extended_prediction
        try:
            out.update(extended_prediction(fit, ratios["delta"]), model="extended")
        except (ValueError, RuntimeError) as exc:   # the others still answer
            out["missing"] = {"extended": str(exc).splitlines()[0]}
    state = fit.get("run_state") or {}
    if state.get("state", "chiral") != "chiral":    # fitted with --allow-non-chiral
        out["run_state"] = state
        missing = f"; the fitted run ends {state['state']}: the discrete model does not describe it"
    else:
        missing = ""
    missing += "".join(f"; no {k} prediction: {why}" for k, why in out.get("missing", {}).items())
    emit(out, args.json, f"predicted steady amplitude R* = {out['R_star_nm']:.6g} nm "
                         f"({out['model']} model; the paper's rule: "
                         f"{out['R_star_nm_paper_rule']:.6g} nm; from {fit['R_star_nm']:.6g} nm)"
                         + missing)
    return 0
