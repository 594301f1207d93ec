"""PARDISO's settings on the plate's own matrices: iterative refinement and weighted matching.

The matrices: the harmonic-balance preconditioner at the chiral δ′ = 0.2 start of
``--mesh`` (general LU, ``steady --model fem``'s one factorisation), the transient's step
matrix and the in-plane stiffness (SPD). Each is factorised with PARDISO's defaults (two
refinement steps a solve; weighted matching for the general one) and with what
``dynamics.linsolve.Factorized`` uses (no refinement; the preconditioner without
matching), in the same run: the factorisation's time (analysis included), the median of
``--solves`` solves of one random right-hand side, and the largest difference from the
defaults' solution relative to it. One JSON line last.

    python benchmarks/pardiso_settings.py [--mesh paper] [--solves 7]
"""
import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

DEFAULTS = {"refine": True, "matching": True}


def compare(name, matrix, symmetric, variants, solves):
    """Each of ``variants`` (label → Factorized keywords) against PARDISO's defaults."""
    from dynamics.linsolve import Factorized

    b = np.random.default_rng(0).standard_normal(matrix.shape[0])
    rows, ref = [], None
    for label, kw in {"defaults": DEFAULTS, **variants}.items():
        t0 = time.perf_counter()
        f = Factorized(matrix, symmetric=symmetric, **kw)
        factor_s = time.perf_counter() - t0
        f.solve(b)                       # the first solve touches the factor's pages
        times = []
        for _ in range(solves):
            t0 = time.perf_counter()
            x = f.solve(b)
            times.append(time.perf_counter() - t0)
        f.release()
        ref = x if ref is None else ref
        rows.append({"matrix": name, "settings": label, "n": int(matrix.shape[0]),
                     "factorize_s": round(factor_s, 3),
                     "solve_s": round(float(np.median(times)), 5),
                     "difference_rel": float(np.abs(x - ref).max() / np.abs(ref).max())})
        print(json.dumps(rows[-1]), flush=True)
    return rows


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
    plate, sim = problem.plate, model.sim
    step = sim.integrator.step_matrix(sim.plate, np.zeros(sim.plate.mass.shape[0]), 0.0, sim.dt)
    unrefined = {"unrefined": {"refine": False}}
    rows = (compare("harmonic-balance preconditioner", problem.preconditioner_matrix(family.guess),
                    False, {**unrefined, "unrefined, no matching": {"refine": False,
                                                                    "matching": False}},
                    args.solves)
            + compare("transient step", step, True, unrefined, args.solves)
            + compare("in-plane stiffness", plate.inplane.stiffness(plate.dx, plate.c_mod,
                                                                    plate.nu),
                      True, unrefined, args.solves))
    base = {r["matrix"]: r for r in rows if r["settings"] == "defaults"}
    print(json.dumps({"benchmark": "pardiso_settings", "mesh": args.mesh, "rows": rows,
                      "min_solve_speedup": round(min(base[r["matrix"]]["solve_s"] / r["solve_s"]
                                                     for r in rows
                                                     if r["settings"] != "defaults"), 2)}))


if __name__ == "__main__":
    main()
