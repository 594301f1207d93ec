"""Transient cost on a mesh: time per step against one back-substitution (the floor).

Baselines in the same run: one solve with the factorised step matrix (what an implicit
step cannot do without), and the probe's steps on the libraries' default BLAS/MKL thread
counts (``simulate`` steps on one thread). Reported: the step time, its ratio to that
floor and to the default threads' step, Newton iterations per step, and the wall time of
a δ′ = 0.1 run of ``--duration-us`` with the default step (30 µs, the paper's run,
unless shortened). One JSON line last.

    python benchmarks/transient.py [--mesh paper] [--duration-us 30] [--probe-us 0.3]
"""
import argparse
import contextlib
import json
import sys
import time
from pathlib import Path
from unittest import mock

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main():
    from dynamics.linsolve import Factorized
    from fem.config import SimulationConfig
    from fem.simulation import Simulation
    from fem.transient import simulate

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="paper")
    ap.add_argument("--duration-us", type=float, default=30.0)
    ap.add_argument("--probe-us", type=float, default=0.3, help="short run timing the steps")
    args = ap.parse_args()
    cfg = SimulationConfig(mesh=args.mesh, delta_prime=0.1, duration_us=args.probe_us,
                           initial_amplitude_nm=1.0)
    sim = Simulation(cfg)
    a = sim.integrator.step_matrix(sim.plate, np.zeros(sim.plate.mass.shape[0]), 0.0, sim.dt)
    t0 = time.perf_counter()
    fac = Factorized(a)
    factor_s = time.perf_counter() - t0
    b = np.random.default_rng(0).standard_normal(a.shape[0])
    t0 = time.perf_counter()
    for _ in range(20):
        fac.solve(b)
    solve_s = (time.perf_counter() - t0) / 20
    t0 = time.perf_counter()
    for _ in range(20):
        sim.plate.force(b * 1e-6, 0.01)
    force_s = (time.perf_counter() - t0) / 20
    r = simulate(cfg, progress=False, sim=sim)
    n = r.meta["newton"]
    step_s = r.meta["wall_s"] / max(n["steps"], 1)
    # the baseline in the same run: the probe on the libraries' default thread counts
    # (simulate's one-thread limit bypassed)
    import fem.transient as transient
    with mock.patch.object(transient, "threadpool_limits", lambda **_: contextlib.nullcontext()):
        r_threads = simulate(cfg, progress=False, sim=sim)
    step_threads_s = r_threads.meta["wall_s"] / max(r_threads.meta["newton"]["steps"], 1)
    full_cfg = SimulationConfig(mesh=args.mesh, delta_prime=0.1, duration_us=args.duration_us)
    full_sim = Simulation(full_cfg, modes=sim.modes, operators=sim.ops)
    t0 = time.perf_counter()
    full = simulate(full_cfg, progress=True, sim=full_sim)
    full_s = time.perf_counter() - t0
    out = {"benchmark": "transient", "mesh": args.mesh, "free_dofs": int(a.shape[0]),
           "sparse_solver": fac.backend, "factorize_s": round(factor_s, 4),
           "back_substitution_s": round(solve_s, 5), "force_evaluation_s": round(force_s, 5),
           "step_s": round(step_s, 5), "step_over_back_substitution": round(step_s / solve_s, 2),
           "step_default_threads_s": round(step_threads_s, 5),
           "one_thread_speedup": round(step_threads_s / step_s, 2),
           "newton_iterations_per_step": round(n["mean_iterations"], 2),
           "steps_per_period": full_cfg.steps_per_period, "run_duration_us": args.duration_us,
           "run_steps": full.meta["steps"], "run_wall_s": round(full_s, 1),
           "run_newton_iterations_per_step": round(full.meta["newton"]["mean_iterations"], 3),
           "run_steady_amplitude_nm": full.meta["results"]["steady_amplitude_nm"]}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
