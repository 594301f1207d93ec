"""The global fit's finite-difference Jacobian: its columns' trajectories in one ensemble
call (fitting/global_fit.py, least_squares' ``workers``) against one call per column
(the same fit with ``workers`` dropped), in the same run, on the same traces: the
plate-like synthetic trimer of docs/fitting.md with 0.01 nm noise. The answers must be
bit for bit the same (each trajectory is integrated on its own). The gain is the
machine's free cores: none where every core is busy. One JSON line last.

    python benchmarks/fit_jacobian.py
"""
import argparse
import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def timed_fit(traces, batched: bool):
    """(seconds, the fit as a dict) of ``fit_traces(traces)``, its Jacobian batched or not."""
    import fitting.global_fit as gf
    from fitting import fit_traces

    real = gf.least_squares

    def one_call_per_column(*args, workers=None, **kwargs):
        return real(*args, **kwargs)
    gf.least_squares = real if batched else one_call_per_column
    try:
        t0 = time.perf_counter()
        fit = fit_traces(traces)
        return time.perf_counter() - t0, fit.to_dict()
    finally:
        gf.least_squares = real


def main():
    import numba

    from fitting.synthetic import synthetic_traces

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.parse_args()
    traces, _ = synthetic_traces(noise_nm=0.01, seed=1)
    timed_fit(traces, True)                      # compile and warm the kernels
    batched_s, batched = timed_fit(traces, True)
    single_s, single = timed_fit(traces, False)
    keys = ("alpha", "delta", "epsilon")
    same = all(batched["global"][k] == single["global"][k] for k in keys)
    print(json.dumps({"benchmark": "fit_jacobian", "cpus": os.cpu_count(),
                      "numba_threads": numba.get_num_threads(),
                      "batched_s": round(batched_s, 2), "one_call_per_column_s": round(single_s, 2),
                      "speedup": round(single_s / batched_s, 2),
                      "evaluations": batched["global"]["evaluations"],
                      "identical": bool(same and batched["global"]["evaluations"]
                                        == single["global"]["evaluations"])}))


if __name__ == "__main__":
    main()
