"""Overhead of a sweep through Dask against the same cases in a plain loop, same run.

200 discrete-model cases (``kind = "trimer"``: a trajectory of the trimer to t = T each,
δ and k on a grid) run (a) in a plain loop in this process on one core and (b) through
``sweeps.run_sweep`` on a LocalCluster of one single-threaded worker, batched (``--batch``),
counting the cluster's start, the tasks, the result files and the table. Both warm the
compiled integrator first. One JSON line last: the ratio (b)/(a) (goal ≤ 1.3).

    python benchmarks/sweep.py [--cases 200] [--t-end 5000] [--batch 20]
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
    ap.add_argument("--t-end", type=float, default=5000.0)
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
        res = run_sweep(spec, trimer_case, tmp, n_workers=1, progress=False)
        dask_s = time.perf_counter() - t0
    same = all(np.allclose(r["steady_amplitude"], l["steady_amplitude"], rtol=0, atol=0)
               for r, l in zip(res.rows, loop))
    print(f"{len(cases)} cases: loop {loop_s:.2f} s, Dask (1 worker, batch {args.batch}, "
          f"cluster start included) {dask_s:.2f} s, ratio {dask_s / loop_s:.3f}, "
          f"identical results: {same}")
    print(json.dumps({"benchmark": "sweep", "sparse_solver": backend_name(), "cases": len(cases),
                      "t_end": args.t_end, "batch": args.batch, "loop_s": round(loop_s, 3),
                      "dask_s": round(dask_s, 3), "ratio": round(dask_s / loop_s, 3),
                      "identical": bool(same)}))


if __name__ == "__main__":
    main()
