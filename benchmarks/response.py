"""200 probe frequencies of the modal plate's linear response: Hill's method against the
driven-transient way (docs/response.md).

Hill: ``studies.response.response_table`` about the zero state at δ′ = 0.015 on
``--mesh`` over the doublet (the whole command's work: the model, the linear monodromy,
the Hill solves, the PSD). Driven transients: ``--transients`` of them (DOP853, rtol 1e-9,
150 µs from rest, a lock-in over the last 30 µs, as in docs/response.md), timed in the same
run and scaled to all 200; their agreement with Hill at those frequencies is reported.
One JSON line last.

    python benchmarks/response.py [--mesh paper] [--transients 2]
"""
import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def driven(model, ports, sidebands, omega, force=1e-4, span=150.0):
    """The response at centroids per nN at ``omega`` of a driven transient from rest."""
    from scipy.integrate import solve_ivp

    from dynamics.drive import Drive, Driven
    from dynamics.protocol import first_order_rhs
    from dynamics.readouts import lock_in_many

    t = np.arange(0, span, 0.005)
    sol = solve_ivp(first_order_rhs(Driven(model, [Drive(0, force, omega)], ports.loads)),
                    (t[0], t[-1]), np.zeros(2 * model.n), method="DOP853", t_eval=t,
                    rtol=1e-9, atol=1e-16)
    half = model.gamma / 2
    freqs = sorted({round(abs(omega + s * half), 12) for s in sidebands} | {half, 3 * half})
    c = lock_in_many(sol.t, ports.readout @ sol.y[:model.n], freqs, 0.2)
    return 2 * c[freqs.index(round(omega, 12))] / force


def main():
    from dynamics.linsolve import backend_name
    from fem.modal import modal_model
    from fem.steady import ModalFamily
    from fem.units import BOLTZMANN_FJ_PER_K
    from studies.response import response_table

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="paper")
    ap.add_argument("--transients", type=int, default=2)
    args = ap.parse_args()
    model = modal_model(args.mesh, 0.015)
    w1 = model.sim.omega1
    omegas = np.linspace(w1 - 1.2, w1 + 1.2, 200)
    t0 = time.perf_counter()
    table = response_table(ModalFamily(model, None), "zero", omegas, 0,
                           300 * BOLTZMANN_FJ_PER_K)
    hill_s = time.perf_counter() - t0
    picks = np.linspace(60, 140, args.transients).astype(int)
    t0 = time.perf_counter()
    measured = [driven(model, model.ports(), table["summary"]["sidebands"], omegas[i])
                for i in picks]
    transient_s = (time.perf_counter() - t0) * len(omegas) / len(picks)
    rows = table["rows"]
    hill = [np.array([10 ** (rows[f"S_{j}0_db"][i] / 20) * np.exp(1j * rows[f"phase_{j}0_rad"][i])
                      for j in range(3)]) * table["summary"]["reference_compliance_nm_per_nN"][0]
            for i in picks]
    rel = max(float(np.abs(np.abs(m) / np.abs(h) - 1).max()) for m, h in zip(measured, hill))
    phase = max(float(np.abs(np.angle(m / h)).max()) for m, h in zip(measured, hill))
    print(f"Hill: 200 frequencies on {args.mesh} in {hill_s:.2f} s; driven transients "
          f"{transient_s:.0f} s for 200 (from {len(picks)}); agreement {rel:.1e} in magnitude, "
          f"{phase:.1e} rad", file=sys.stderr)
    print(json.dumps({"benchmark": "response", "mesh": args.mesh, "frequencies": 200,
                      "hill_s": hill_s, "driven_transients_s": transient_s,
                      "speedup": transient_s / hill_s, "transients_timed": len(picks),
                      "max_relative_magnitude_difference": rel,
                      "max_phase_difference_rad": phase, "sparse_solver": backend_name()}))


if __name__ == "__main__":
    main()
