"""200 probe frequencies of the plate's linear response about its zero state at δ′ = 0.015:
Hill's method against the driven-transient way, on the modal model and the full plate
(docs/response.md).

Modal: ``studies.response.response_table`` over the doublet (the command's work: the
linear monodromy, the Hill solves, the PSD at 300 K); ``--transients`` driven modal
transients (DOP853, rtol 1e-9, 150 µs from rest, F = 1e-5 nN, a lock-in over the last 30 µs), timed in
the same run and scaled to all 200, with their agreement with Hill. Full plate:
``studies.response.plate_response_table`` (projected Hill, PSD included); its driven
transients are too long to run (150 µs each), so their cost is the full plate's own
transient step measured here over 0.2 µs (``simulate --linear``) scaled to 150 µs × 200.
One JSON line last.

    python benchmarks/response.py [--mesh paper] [--transients 2] [--no-fem]
"""
import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def driven(model, ports, sidebands, omega, force=1e-5, span=150.0):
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
    ap.add_argument("--no-fem", action="store_true", help="the modal model only")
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
    # against the modal model's own Hill response (the table adds the residual
    # flexibility of the modes left out, which a modal transient does not have)
    from dynamics.hill import HillSystem

    system = HillSystem.about(model, 4 * np.pi / model.gamma, None, 0.0, 8)
    ports = model.ports()
    hill = [system.response([omegas[i]], ports.loads, ports.readout).direct[0, :, 0]
            for i in picks]
    rel = max(float(np.abs(np.abs(m) / np.abs(h) - 1).max()) for m, h in zip(measured, hill))
    phase = max(float(np.abs(np.angle(m / h)).max()) for m, h in zip(measured, hill))
    print(f"modal Hill: 200 frequencies on {args.mesh} in {hill_s:.2f} s; driven transients "
          f"{transient_s:.0f} s for 200 (from {len(picks)}); agreement {rel:.1e} in magnitude, "
          f"{phase:.1e} rad", file=sys.stderr)
    out = {"benchmark": "response", "mesh": args.mesh, "frequencies": 200,
           "modal_hill_s": hill_s, "modal_driven_transients_s": transient_s,
           "modal_speedup": transient_s / hill_s, "transients_timed": len(picks),
           "max_relative_magnitude_difference": rel, "max_phase_difference_rad": phase}
    if not args.no_fem:
        out.update(_full_plate(model, omegas, args.mesh))
    out["sparse_solver"] = backend_name()
    print(json.dumps(out))


def _full_plate(model, omegas, mesh) -> dict:
    """The full plate's 200 frequencies, and its transient's cost per µs scaled."""
    import subprocess
    import tempfile

    from fem.units import BOLTZMANN_FJ_PER_K
    from studies.response import plate_response_table

    t0 = time.perf_counter()
    table = plate_response_table(model, omegas, 0, 300 * BOLTZMANN_FJ_PER_K)
    hill_s = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        run = subprocess.run([sys.executable, "-m", "studies", "simulate", "--mesh", mesh,
                              "--delta-prime", "0.015", "--duration-us", "0.2", "--linear",
                              "--quiet", "--json", "-o", f"{tmp}/r"], capture_output=True,
                             text=True, check=True)
    step_s = json.loads(run.stdout.strip().splitlines()[-1])["wall_s"]
    transient_s = step_s / 0.2 * 150 * len(omegas)
    print(f"full plate Hill: 200 frequencies in {hill_s:.1f} s "
          f"({len(table['summary']['band']['anchors'])} anchors); driven transients "
          f"~{transient_s / 3600:.0f} h (0.2 µs took {step_s:.1f} s)", file=sys.stderr)
    return {"fem_hill_s": hill_s, "fem_driven_transients_s_estimated": transient_s,
            "fem_speedup": transient_s / hill_s,
            "fem_max_residual": table["summary"]["band"]["max_residual"]}


if __name__ == "__main__":
    main()
