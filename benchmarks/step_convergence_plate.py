"""Time-step study of the full plate transient, by continuation of a settled run.

A 40 µs run to the steady state costs ~10 min on `coarse` per setting; the steady state
does not depend on the integrator setting to first order, so each setting instead
continues the end state of one settled run (``--from RUN.npz``, written by
`chiral-plates simulate`) for ``--duration-us`` (12 µs) and reads the steady amplitude
(refined peaks of the 0.01 µs Hermite output, the production read-out) in 2 µs windows:
the last window is the value, the earlier ones show that it has settled. The pump phase
is kept continuous across the change of Γ (t0 → t0 Γ_old/Γ_new). A control setting equal
to the source run's must reproduce its amplitude. One JSON line last.

    python benchmarks/step_convergence_plate.py --from RUN.npz \
        --settings '{"steps_per_period": 50}' '{"steps_per_period": 100}' …
"""
import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

DEFAULT_SETTINGS = [{"steps_per_period": n, "rho_inf": 0.9, "prewarp_modes": 0} for n in (50, 100, 200)] + \
    [{"steps_per_period": 100, "rho_inf": 0.9, "prewarp_modes": 0, "frequency_correction": False}] + \
    [{"steps_per_period": n, "rho_inf": 0.9, "prewarp_modes": 40} for n in (50, 100)]


def continue_run(source: str, override: dict, duration_us: float) -> dict:
    from fem.linsolve import Factorized
    from fem.probes import hermite, steady_amplitudes
    from fem.transient import NM_PER_UM, Simulation, SimulationConfig

    meta = json.loads(Path(source).with_suffix(".json").read_text())
    cfg = SimulationConfig.from_dict({**meta["config"], **override})
    sim = Simulation(cfg)
    plate, integ, dt = sim.problem, sim.integrator, sim.dt     # prewarped where configured
    with np.load(source) as d:
        y, v, t_end = d["final_y"].copy(), d["final_v"].copy(), float(d["final_t_us"])
    t0 = t_end * meta["gamma_rad_per_us"] / sim.gamma
    s = integ.init(plate, y, v, t0, sim.solve_mass())
    factor = integ.factorize(plate, np.zeros_like(y), t0, dt, Factorized)
    t_out = t0 + np.arange(0.0, duration_us + 1e-9, 0.01)
    w = np.full((3, len(t_out)), np.nan)
    wall, iterations = time.perf_counter(), 0
    n_steps = int(np.ceil(duration_us / dt))
    for _ in range(n_steps):
        new = integ.step(plate, s, dt, factor, cfg.newton_tol, max_iterations=60)
        iterations += new.iterations
        sel = np.flatnonzero((t_out > s.t) & (t_out <= new.t + 1e-12))
        if len(sel):
            w[:, sel] = hermite(s.t, new.t, plate.probe @ s.x, plate.probe @ s.v,
                                plate.probe @ new.x, plate.probe @ new.v, t_out[sel]) * NM_PER_UM
        s = new
    ok = np.isfinite(w[0])
    t_out, w = t_out[ok], w[:, ok]
    windows = []
    for t_hi in np.arange(2.0, duration_us + 1e-9, 2.0):
        m = (t_out >= t0 + t_hi - 2) & (t_out <= t0 + t_hi)
        amp = steady_amplitudes(t_out[m], w[:, m], fraction=1.0, settled=[True] * 3)
        windows.append(float(np.mean(amp)))
    return {"settings": override, "steps_per_period": cfg.steps_per_period,
            "rho_inf": cfg.rho_inf, "method": cfg.method, "prewarp_modes": cfg.prewarp_modes,
            "frequency_correction": cfg.frequency_correction, "amplitude_nm": windows[-1],
            "windows_nm": windows, "iterations_per_step": iterations / n_steps,
            "wall_s": time.perf_counter() - wall, "ms_per_step": 1e3 * (time.perf_counter() - wall) / n_steps}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--from", dest="source", required=True, help="settled RUN.npz to continue")
    ap.add_argument("--duration-us", type=float, default=12.0)
    ap.add_argument("--settings", nargs="+", type=json.loads, default=DEFAULT_SETTINGS,
                    help="JSON objects of SimulationConfig keys to change")
    args = ap.parse_args()
    rows = []
    for override in args.settings:
        row = continue_run(args.source, override, args.duration_us)
        rows.append(row)
        print(f"{json.dumps(override):60s} {row['amplitude_nm']:.4f} nm  windows "
              + " ".join(f"{x:.4f}" for x in row["windows_nm"])
              + f"  {row['iterations_per_step']:.2f} it/step", flush=True)
    print(json.dumps({"benchmark": "step_convergence_plate", "source": args.source,
                      "duration_us": args.duration_us, "rows": rows}))


if __name__ == "__main__":
    main()
