"""Modal model against the full transient for the same δ′ = 0.1 run, in the same session.

Both integrate ``--duration-us`` (30 µs, the paper's run) on ``--mesh`` from the default
start; the ratio of wall times is the speed-up (goal ≥ 100×), and the steady
amplitudes are printed side by side. ``--full-us`` shortens the full run and scales
its time (per simulated µs) when a 30 µs full run does not fit. One JSON line last.
"""
import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main():
    from fem.modal import DEFAULT_MODES, simulate_modal
    from fem.modal_operators import modal_operators
    from fem.config import SimulationConfig
    from fem.simulation import Simulation
    from fem.transient import simulate

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="paper")
    ap.add_argument("--duration-us", type=float, default=30.0)
    ap.add_argument("--full-us", type=float, default=None,
                    help="simulate only this much with the full model and scale its time")
    ap.add_argument("--modes", type=int, default=None, help="default: fem.modal.DEFAULT_MODES")
    args = ap.parse_args()
    cfg = SimulationConfig(mesh=args.mesh, delta_prime=0.1, duration_us=args.duration_us)
    sim = Simulation(cfg)
    # cold: the modal basis and its quartic built here; warm: read from the on-disk cache
    t0 = time.perf_counter()
    simulate_modal(cfg, n_modes=args.modes, progress=False, sim=sim, use_cache=False)
    modal_cold_s = time.perf_counter() - t0
    modal_operators(sim, args.modes or DEFAULT_MODES)      # store it (untimed)
    t0 = time.perf_counter()
    modal = simulate_modal(cfg, n_modes=args.modes, progress=False, sim=sim)
    modal_s = time.perf_counter() - t0
    full_us = args.full_us or args.duration_us
    full_cfg = SimulationConfig.from_dict({**cfg.to_dict(), "duration_us": full_us})
    full_sim = Simulation(full_cfg, modes=sim.modes, operators=sim.ops)   # set-up not scaled
    t0 = time.perf_counter()
    full = simulate(full_cfg, progress=False, sim=full_sim)
    full_s = (time.perf_counter() - t0) * args.duration_us / full_us
    from dynamics.linsolve import backend_name

    out = {"benchmark": "modal", "mesh": args.mesh, "sparse_solver": backend_name(),
           "modes": modal.meta["model"]["n_modes"],
           "duration_us": args.duration_us, "modal_s": round(modal_s, 2),
           "modal_cold_s": round(modal_cold_s, 2), "speedup_cold": round(full_s / modal_cold_s, 1),
           "full_s": round(full_s, 1), "full_measured_us": full_us,
           "speedup": round(full_s / modal_s, 1),
           "modal_steady_amplitude_nm": modal.meta["results"]["steady_amplitude_nm"],
           "full_steady_amplitude_nm": full.meta["results"]["steady_amplitude_nm"]
           if full_us == args.duration_us else None}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
