"""Time-step study of the full plate transient, by continuation of a settled run.

A 40 µs run to the steady state costs ~10 min on `coarse` per setting; the steady state
does not depend on the integrator setting to first order, so each setting instead
continues the end state of one settled run (``--from RUN.npz``, written by
`chiral-plates simulate`) for ``--duration-us`` (12 µs) and reads the steady amplitude
(refined peaks of the 0.01 µs Hermite output, the production read-out) in 2 µs windows:
the last window is the value, the earlier ones show that it has settled. Each setting is
a `simulate` continuation (``initial_run``): time and pump phase go on from the source's
end, also across a change of Γ. A control setting equal to the source run's must
reproduce its amplitude. One JSON line last.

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

from dynamics.linsolve import backend_name  # noqa: E402

DEFAULT_SETTINGS = [{"steps_per_period": n, "rho_inf": 0.9, "prewarp_modes": 0} for n in (50, 100, 200)] + \
    [{"steps_per_period": 100, "rho_inf": 0.9, "prewarp_modes": 0, "frequency_correction": False}] + \
    [{"steps_per_period": n, "rho_inf": 0.9, "prewarp_modes": 40} for n in (50, 100)]


def continue_run(source: str, override: dict, duration_us: float) -> dict:
    from dynamics.readouts import steady_amplitudes
    from fem.config import SimulationConfig
    from fem.transient import simulate

    meta = json.loads(Path(source).with_suffix(".json").read_text())
    cfg = SimulationConfig.from_dict({**meta["config"], **override, "initial_run": str(source),
                                      "duration_us": duration_us})
    wall = time.perf_counter()
    res = simulate(cfg, progress=False)        # continues time and pump phase of the source
    wall = time.perf_counter() - wall
    t, w, t0 = res.time_us, res.w_nm, res.time_us[0]
    windows = []
    for t_hi in np.arange(2.0, duration_us + 1e-9, 2.0):
        m = (t >= t0 + t_hi - 2) & (t <= t0 + t_hi)
        amp = steady_amplitudes(t[m], w[:, m], fraction=1.0, settled=[True] * 3)
        windows.append(float(np.mean(amp)))
    newton = res.meta["newton"]
    return {"settings": override, "steps_per_period": cfg.steps_per_period,
            "rho_inf": cfg.rho_inf, "method": cfg.method, "prewarp_modes": cfg.prewarp_modes,
            "frequency_correction": cfg.frequency_correction, "amplitude_nm": windows[-1],
            "windows_nm": windows, "iterations_per_step": newton["mean_iterations"],
            "status": res.meta["status"], "wall_s": wall,
            "ms_per_step": 1e3 * wall / max(newton["steps"], 1)}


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
    print(json.dumps({"benchmark": "step_convergence_plate",
                      "sparse_solver": backend_name(), "source": args.source,
                      "duration_us": args.duration_us, "rows": rows}))


if __name__ == "__main__":
    main()
