"""The global fit's ring integrator: DOP853 at the fit's tolerance (fitting/global_fit.py
RING_METHOD, RING_RTOL) against the compiled RK45 at rtol 1e-9 that it replaced, in the
same run, on the same traces: the plate-like synthetic trimer of docs/fitting.md with
0.01 nm noise (the trimer fit), and with ``--run RUN`` a simulated run (the extended
fit's A1 singlets as well, from the run's own plate). Reports the seconds, the
evaluations and how far the fitted α, δ, ε moved, in their standard errors. One JSON
line last.

    OMP_NUM_THREADS=1 python benchmarks/fit_integrator.py [--run RUN]
"""
import argparse
import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

BASELINE = ("RK45", 1e-9, 1e-12)


def timed_fit(traces, integrator, extended=None):
    """(seconds, the fit as a dict) of ``fit_traces`` with the ring integrated by
    ``integrator`` = (method, rtol, atol), restored afterwards; ``extended`` the run's
    singlets and δ′ (reduction.parameters.run_internal_resonance) for the extended fit."""
    import fitting.global_fit as gf
    from fitting import fit_traces

    kept = gf.RING_METHOD, gf.RING_RTOL, gf.RING_ATOL
    gf.RING_METHOD, gf.RING_RTOL, gf.RING_ATOL = integrator
    try:
        t0 = time.perf_counter()
        fit = fit_traces(traces, **({"internal_resonance": extended["internal_resonance"],
                                     "delta_prime": extended["delta_prime"]} if extended else {}))
        return time.perf_counter() - t0, fit.to_dict()
    finally:
        gf.RING_METHOD, gf.RING_RTOL, gf.RING_ATOL = kept


def _moved(new: dict, old: dict, which: str) -> dict:
    return {k: abs(new[which][k]["value"] - old[which][k]["value"]) / old[which][k]["stderr"]
            for k in ("alpha", "delta", "epsilon")}


def _traces(run):
    """The traces and the extended fit's singlets and δ′ (None for the synthetic trimer)."""
    if run is None:
        from fitting.synthetic import synthetic_traces
        return synthetic_traces(noise_nm=0.01, seed=1)[0], None
    from fitting.traces import load_traces
    from reduction.parameters import run_internal_resonance
    return load_traces(run), run_internal_resonance(run)


def main():
    import fitting.global_fit as gf

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", default=None, help="a simulated run (its .npz or prefix)")
    args = ap.parse_args()
    traces, extended = _traces(args.run)
    taken = (gf.RING_METHOD, gf.RING_RTOL, gf.RING_ATOL)
    timed_fit(traces, taken, extended)               # compile and warm the kernels
    timed_fit(traces, BASELINE, extended)
    new_s, new = timed_fit(traces, taken, extended)
    old_s, old = timed_fit(traces, BASELINE, extended)
    which = [w for w in ("global", "global_extended") if w in new]
    print(json.dumps({
        "benchmark": "fit_integrator", "cpus": os.cpu_count(),
        "traces": args.run or "synthetic trimer, 0.01 nm noise",
        "integrator": list(taken), "baseline": list(BASELINE),
        "integrator_s": round(new_s, 2), "baseline_s": round(old_s, 2),
        "speedup": round(old_s / new_s, 2),
        "evaluations": {w: [new[w]["evaluations"], old[w]["evaluations"]] for w in which},
        "moved_in_stderr": {w: _moved(new, old, w) for w in which}}))


if __name__ == "__main__":
    main()
