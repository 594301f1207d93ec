"""The cost of a second BLAS thread in a process that shares the cores: the modal
quartic's force (fem/quartic.py's dsymv on the default 34-mode quartic, 595 × 595) called on one
and on two BLAS threads, alone and beside ``--busy`` processes that each do a fixed
amount of work on one core (as a map's sample workers do beside its curves,
docs/maps.md). Beside them the figure that counts is the makespan (the wall time until
the forces and the others' work are all done): an idle BLAS thread spins for its next
call on a core that another process needs. One JSON line last.

    python benchmarks/blas_threads.py [--modes N] [--busy 2]
"""
import argparse
import json
import multiprocessing as mp
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from modal_force import per_call_us  # noqa: E402  (the same timer: best of three batches)


def work(count: int) -> None:
    """A fixed amount of work on one core."""
    for _ in range(count):
        sum(range(10_000))


def makespan(quartic, q, threads: int, calls: int, busy: int, count: int) -> dict:
    """Wall time until ``calls`` forces on ``threads`` BLAS threads and ``busy``
    processes' ``count`` units of work are all done, and the forces' own time (s)."""
    from threadpoolctl import threadpool_limits

    others = [mp.Process(target=work, args=(count,)) for _ in range(busy)]
    with threadpool_limits(limits=threads):
        t0 = time.perf_counter()
        for p in others:
            p.start()
        for _ in range(calls):
            quartic.force(q)
        forces = time.perf_counter() - t0
        for p in others:
            p.join()
    return {"forces_s": round(forces, 2), "makespan_s": round(time.perf_counter() - t0, 2)}


def timings(quartic, q, calls: int) -> dict:
    """µs a force at one and at two BLAS threads."""
    from threadpoolctl import threadpool_limits

    out = {}
    for threads in (1, 2):
        with threadpool_limits(limits=threads):
            out[f"{threads}_thread_us"] = round(per_call_us(lambda: quartic.force(q), calls), 1)
    return out


def main() -> None:
    from fem.modal import DEFAULT_MODES
    from fem.quartic import StretchingQuartic

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--modes", type=int, default=DEFAULT_MODES)
    ap.add_argument("--busy", type=int, default=os.cpu_count() or 1,
                    help="processes that hold a core each during the loaded timing")
    ap.add_argument("--calls", type=int, default=2000, help="forces of the idle timing")
    ap.add_argument("--loaded-calls", type=int, default=40_000,
                    help="forces beside the busy processes")
    ap.add_argument("--work", type=int, default=20_000,
                    help="units of work of each busy process")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    pairs = len(StretchingQuartic.mode_pairs(args.modes))
    a = rng.standard_normal((pairs, pairs))
    quartic = StretchingQuartic(None, np.empty((0, args.modes)), a + a.T)
    q = rng.standard_normal(args.modes)
    idle = timings(quartic, q, args.calls)
    t0 = time.perf_counter()
    work(args.work)
    work_s = time.perf_counter() - t0
    loaded = {f"{t}_thread": makespan(quartic, q, t, args.loaded_calls, args.busy, args.work)
              for t in (1, 2)}
    print(json.dumps({"benchmark": "blas_threads", "modes": args.modes, "pairs": pairs,
                      "cores": os.cpu_count(), "idle_us_a_force": idle,
                      "busy_processes": args.busy, "busy_work_alone_s": round(work_s, 2),
                      "loaded_forces": args.loaded_calls, "loaded": loaded,
                      "makespan_two_over_one": round(loaded["2_thread"]["makespan_s"]
                                                     / loaded["1_thread"]["makespan_s"], 2)}))

if __name__ == "__main__":
    main()
