"""Overhead of a sweep through Dask against the same cases in a plain loop, same run.

200 discrete-model cases (``kind = "trimer"``: a trajectory of the trimer to t = T each,
δ and k on a grid) run (a) in a plain loop in this process on one core and (b) through
``sweeps.run_sweep`` on a LocalCluster of one single-threaded worker, batched (``--batch``),
counting the cluster's start, the tasks, the result files and the table, and (c) the
same on an already running one-worker cluster. t = 10000 is `trimer trajectory`'s
default. One JSON line last: the ratios (b)/(a) and (c)/(a) (goal ≤ 1.3).

    python benchmarks/sweep.py [--cases 200] [--t-end 10000] [--batch 20]
"""
import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dynamics.linsolve import backend_name  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=200)
    ap.add_argument("--t-end", type=float, default=10000.0)
    ap.add_argument("--batch", type=int, default=20)
    args = ap.parse_args()

    from studies.sweepcases import trimer_case
    from sweeps import run_sweep
    from sweeps.spec import SweepSpec

    n_delta = 20
    deltas = np.round(np.linspace(0.05, 0.5, n_delta), 6).tolist()
    ks = np.round(np.linspace(0.5, 2.0, max(1, args.cases // n_delta)), 6).tolist()
    spec = SweepSpec("trimer", {"epsilon": 0.01, "t_end": args.t_end}, {"k": ks, "delta": deltas},
                     batch=args.batch)
    cases = spec.expand()
    trimer_case(cases[0], None)                      # compile once, outside both timings
    t0 = time.perf_counter()
    loop = [trimer_case(c, None) for c in cases]
    loop_s = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        res = run_sweep(spec, trimer_case, Path(tmp) / "cold", n_workers=1, progress=False)
        cold_s = time.perf_counter() - t0
        # the same on a running one-worker cluster (its start and first import not counted)
        from sweeps import open_client
        client, cluster = open_client(n_workers=1)
        client.submit(trimer_case, cases[0], None, pure=False).result()
        t0 = time.perf_counter()
        warm = run_sweep(spec, trimer_case, Path(tmp) / "warm", scheduler=cluster.scheduler_address,
                         progress=False)
        warm_s = time.perf_counter() - t0
        client.close()
        cluster.close()
    same = all(r["steady_amplitude"] == l["steady_amplitude"] == w["steady_amplitude"]
               for r, w, l in zip(res.rows, warm.rows, loop))
    print(f"{len(cases)} cases (t_end {args.t_end:g}): loop {loop_s:.2f} s; Dask, 1 worker, batch "
          f"{args.batch}: {cold_s:.2f} s with the cluster's start (ratio {cold_s / loop_s:.3f}), "
          f"{warm_s:.2f} s on a running cluster (ratio {warm_s / loop_s:.3f}); identical: {same}")
    print(json.dumps({"benchmark": "sweep", "sparse_solver": backend_name(), "cases": len(cases),
                      "t_end": args.t_end, "batch": args.batch, "loop_s": round(loop_s, 3),
                      "dask_s": round(cold_s, 3), "ratio": round(cold_s / loop_s, 3),
                      "dask_running_cluster_s": round(warm_s, 3),
                      "ratio_running_cluster": round(warm_s / loop_s, 3), "identical": bool(same)}))


if __name__ == "__main__":
    main()
