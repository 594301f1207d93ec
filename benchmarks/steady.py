"""Steady state directly against the transient that waits for it, in the same run.

``--model modal`` (default): the chiral periodic orbit of the modal model of ``--mesh``
at each δ′ (Newton shooting over T/6 from the a-priori averaged fixed point, whose
computation is counted) against the 30 µs modal transient of the same prepared model
(the run the paper's protocol needs), with their steady amplitudes side by side. The
set-up (operators, eigen study, modal basis) is shared and not counted for either. One
JSON line last.

``--model fem``: the full plate's steady state by harmonic balance (``fem_steady``: the
modal orbit it starts from, Newton–Krylov, Floquet; everything after the shared set-up
counted) against the full transient's cost per simulated µs, measured in the same run on
a ``--probe-us`` stretch of the default transient (generalized-α, 100 steps per period,
40 modes prewarped) continued from the steady state itself (so its Newton iterations are
those of the settled motion), scaled to ``--duration-us``.

    python benchmarks/steady.py [--mesh paper] [--delta-prime 0.1 0.2] [--duration-us 30]
    python benchmarks/steady.py --model fem [--mesh paper] [--probe-us 0.2]
"""
import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def modal_rows(args):
    from dynamics.linsolve import backend_name
    from fem.modal import modal_model, simulate_modal
    from reduction.starts import modal_family
    from studies.families import steady

    rows = []
    for dp in args.delta_prime:
        model = modal_model(args.mesh, dp, args.modes)
        t0 = time.perf_counter()     # the start (a-priori r*, c*) counts with the steady state
        orbit = steady(modal_family(model))
        steady_s = time.perf_counter() - t0
        cfg = model.sim.cfg.replace(duration_us=args.duration_us, initial="ccw" if dp > 0.15 else "mode1")
        t0 = time.perf_counter()
        run = simulate_modal(cfg, n_modes=model.n, progress=False, sim=model.sim)
        transient_s = time.perf_counter() - t0
        amp_t = run.summary["steady_amplitude_nm"]
        rows.append({"delta_prime": dp, "steady_s": round(steady_s, 3),
                     "transient_s": round(transient_s, 2), "ratio": round(transient_s / steady_s, 1),
                     "steady_amplitude_nm": orbit["amplitude_nm"][0], "iterations": orbit["iterations"],
                     "transient_amplitude_nm": None if amp_t is None else float(np.mean(amp_t)),
                     "relative_difference": None if amp_t is None else
                     float(np.mean(amp_t) / orbit["amplitude_nm"][0] - 1)})
        print(json.dumps(rows[-1]), flush=True)
    return {"benchmark": "steady", "model": "modal", "mesh": args.mesh,
            "modes": args.modes or 34, "sparse_solver": backend_name(), "rows": rows,
            "min_ratio": min(r["ratio"] for r in rows)}


def fem_rows(args):
    import tempfile

    from dynamics.linsolve import backend_name
    from fem.config import SimulationConfig
    from fem.transient import simulate
    from fem.modal import modal_model
    from studies.fem_steady import fem_steady, write_orbit_run

    rows = []
    for dp in args.delta_prime:
        modal_model(args.mesh, dp)          # the shared set-up (operators, modes, basis): cached
        t0 = time.perf_counter()
        out = fem_steady(args.mesh, dp, harmonics=args.harmonics)
        steady_s = time.perf_counter() - t0
        orbit = out.pop("_orbit")
        with tempfile.TemporaryDirectory() as tmp:
            state = write_orbit_run(f"{tmp}/state", orbit, out)[0]
            cfg = SimulationConfig(mesh=args.mesh, delta_prime=dp, duration_us=args.probe_us,
                                   initial_run=state)
            from fem.simulation import Simulation
            sim = Simulation(cfg)          # its set-up is not counted either
            t0 = time.perf_counter()
            simulate(cfg, progress=False, sim=sim)
            per_us = (time.perf_counter() - t0) / args.probe_us
        transient_s = per_us * args.duration_us
        rows.append({"delta_prime": dp, "steady_s": round(steady_s, 1),
                     "transient_s_per_us": round(per_us, 2),
                     "transient_s": round(transient_s, 1),
                     "ratio": round(transient_s / steady_s, 1),
                     "amplitude_nm": out["amplitude_nm"][0],
                     "amplitude_nm_transient_readout": out["amplitude_nm_transient_readout"][0],
                     "modal_amplitude_nm": out["modal_amplitude_nm"][0],
                     "harmonics": out["harmonics"], "iterations": out["iterations"],
                     "krylov_iterations": out["krylov_iterations"], "stable": out["stable"]})
        print(json.dumps(rows[-1]), flush=True)
    return {"benchmark": "steady", "model": "fem", "mesh": args.mesh,
            "duration_us": args.duration_us, "sparse_solver": backend_name(), "rows": rows,
            "min_ratio": min(r["ratio"] for r in rows)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", choices=["modal", "fem"], default="modal")
    ap.add_argument("--probe-us", type=float, default=0.2,
                    help="fem: the timed stretch of the transient (µs)")
    ap.add_argument("--harmonics", type=int, nargs="+", default=None, help="fem: kept harmonics")
    ap.add_argument("--mesh", default="paper")
    ap.add_argument("--delta-prime", type=float, nargs="+", default=[0.1, 0.2])
    ap.add_argument("--duration-us", type=float, default=30.0)
    ap.add_argument("--modes", type=int, default=None)
    args = ap.parse_args()
    print(json.dumps(fem_rows(args) if args.model == "fem" else modal_rows(args)))


if __name__ == "__main__":
    main()
