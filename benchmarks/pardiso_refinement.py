"""PARDISO solves with and without iterative refinement, on the plate's own matrices.

The matrices: the harmonic-balance preconditioner at the chiral δ′ = 0.2 start of
``--mesh`` (general LU, ``steady --model fem``'s one factorisation), the transient's step
matrix and the in-plane stiffness (SPD). Each is factorised twice, with PARDISO's default
two refinement steps a solve (``refine=True``) and without (``dynamics.linsolve``'s
default), and ``--solves`` solves of one random right-hand side are timed for each in the
same run (median), with the largest difference between the two solutions relative to the
refined one. One JSON line last.

    python benchmarks/pardiso_refinement.py [--mesh paper] [--solves 7]
"""
import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def compare(name, matrix, symmetric, solves):
    """Factorisation and median solve times with and without refinement, and the gap."""
    from dynamics.linsolve import Factorized

    b = np.random.default_rng(0).standard_normal(matrix.shape[0])
    row, x = {"matrix": name, "n": int(matrix.shape[0]), "nnz": int(matrix.nnz)}, {}
    for refine in (True, False):
        t0 = time.perf_counter()
        f = Factorized(matrix, symmetric=symmetric, refine=refine)
        factor_s = time.perf_counter() - t0
        f.solve(b)                       # the first solve touches the factor's pages
        times = []
        for _ in range(solves):
            t0 = time.perf_counter()
            x[refine] = f.solve(b)
            times.append(time.perf_counter() - t0)
        key = "refined" if refine else "unrefined"
        row[f"{key}_factorize_s"] = round(factor_s, 3)
        row[f"{key}_solve_s"] = round(float(np.median(times)), 5)
        f.release()
    row["speedup"] = round(row["refined_solve_s"] / row["unrefined_solve_s"], 2)
    row["max_difference_rel"] = float(np.abs(x[True] - x[False]).max() / np.abs(x[True]).max())
    print(json.dumps(row), flush=True)
    return row


def main():
    from fem.harmonic_balance import HARMONICS
    from fem.modal import modal_model
    from fem.plate_family import PlateFamily
    from studies.fem_steady import modal_orbit

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="paper")
    ap.add_argument("--solves", type=int, default=7)
    args = ap.parse_args()
    model = modal_model(args.mesh, 0.2)
    family = PlateFamily.of_modal(modal_orbit(model, "chiral"), HARMONICS)
    problem = family.problem()
    plate = problem.plate
    sim = model.sim
    step = sim.integrator.step_matrix(sim.plate, np.zeros(sim.plate.mass.shape[0]), 0.0, sim.dt)
    rows = [compare("harmonic-balance preconditioner", problem.preconditioner_matrix(family.guess),
                    False, args.solves),
            compare("transient step", step, True, args.solves),
            compare("in-plane stiffness", plate.inplane.stiffness(plate.dx, plate.c_mod, plate.nu),
                    True, args.solves)]
    print(json.dumps({"benchmark": "pardiso_refinement", "mesh": args.mesh, "rows": rows,
                      "min_speedup": min(r["speedup"] for r in rows)}))


if __name__ == "__main__":
    main()
