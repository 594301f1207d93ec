"""The harmonic balance's block Gauss–Seidel preconditioner against each harmonic's block
alone (the preconditioner before it), in the same run.

At each δ′ the full plate's steady state is solved twice from the same modal orbit lifted
to the mesh (``fem.harmonic_balance.solve_harmonic_balance``, the ``steady --model fem``
solve): with the sweep over the neighbouring harmonics' couplings (``reach`` 2, the
default) and with each harmonic's block alone (``reach`` 0). Jacobian products (the
count that does not move with the host), wall time and the amplitudes' difference. The
modal model, the plate and its block pattern are built first and not counted. One JSON line last.

    python benchmarks/harmonic_preconditioner.py [--mesh paper] [--delta-prime 0.1 0.17 0.2]
        [--tol 1e-9] [--device examples/devices/ring5.toml]
"""
import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def solve_with(problem, start, reach: int, tol: float):
    """The steady state with the sweep reaching ``reach`` harmonics apart."""
    from fem.harmonic_balance import solve_harmonic_balance
    from fem.harmonic_preconditioner import BlockGaussSeidel

    problem.preconditioner = lambda x: BlockGaussSeidel(problem, x, reach=reach).solve
    t0 = time.perf_counter()
    orbit = solve_harmonic_balance(problem, start, tol=tol)
    return orbit, time.perf_counter() - t0


def main() -> None:
    from fem.device import Device, plate_part
    from fem.harmonic_balance import HARMONICS
    from fem.harmonic_preconditioner import BlockGaussSeidel
    from fem.modal import modal_model
    from fem.plate_family import PlateFamily
    from studies.fem_steady import modal_orbit

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="paper")
    ap.add_argument("--device", default=None, help="a device file (its mesh and plate)")
    ap.add_argument("--delta-prime", type=float, nargs="+", default=[0.1, 0.17, 0.2])
    ap.add_argument("--tol", type=float, default=1e-9,
                    help="relative residual (the branch correctors' 1e-9 by default)")
    args = ap.parse_args()
    mesh, plate, modes, q_factor = args.mesh, None, None, None
    if args.device:
        device = Device.read(args.device)
        rest, plate = plate_part(device.config_fields())
        mesh, modes, q_factor = rest["mesh"], device.modes, rest.get("q_factor")
    rows = []
    for dp in args.delta_prime:
        model = modal_model(mesh, dp, modes, q_factor, plate=plate)
        family = PlateFamily.of_modal(modal_orbit(model, "chiral"), HARMONICS)
        problem, start = family.problem(), family.guess
        BlockGaussSeidel(problem, start)     # the plate's block pattern, built once: not counted
        row = {"delta_prime": dp}
        orbits = {}
        for label, reach in (("sweep", 2), ("blocks_alone", 0)):
            orbit, wall = solve_with(problem, start, reach, args.tol)
            orbits[label] = orbit
            row[f"{label}_jacobian_products"] = int(sum(orbit.krylov_iterations))
            row[f"{label}_newton"] = orbit.iterations
            row[f"{label}_wall_s"] = round(wall, 2)
        a, b = (np.array(family.readout(orbits[k]).amplitude_nm) for k in ("sweep", "blocks_alone"))
        row["amplitude_nm"] = float(a[0])
        row["amplitude_difference_rel"] = float(np.abs(a - b).max() / np.abs(b).max())
        row["product_ratio"] = round(row["blocks_alone_jacobian_products"]
                                     / row["sweep_jacobian_products"], 3)
        row["wall_ratio"] = round(row["blocks_alone_wall_s"] / row["sweep_wall_s"], 3)
        rows.append(row)
        print(json.dumps(row), flush=True)
    print(json.dumps({"benchmark": "harmonic_preconditioner", "mesh": mesh,
                      "device": args.device, "tol": args.tol, "rows": rows,
                      "min_product_ratio": min(r["product_ratio"] for r in rows),
                      "min_wall_ratio": min(r["wall_ratio"] for r in rows)}))


if __name__ == "__main__":
    main()
