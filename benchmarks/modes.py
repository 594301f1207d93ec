"""Eigen-study timings per preset: mesh size, dofs, assembly, eigen solve, ω0.

Baseline in the same run: a fresh assembly of the Argyris operators (no cache)
against loading them from the on-disk cache; the ratio is the speed-up every
later call on the same mesh gets. Prints one JSON line last.

    python benchmarks/modes.py [--presets coarse paper fine]
"""
import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dynamics.linsolve import backend_name  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--presets", nargs="+", default=["coarse", "paper", "fine"])
    args = ap.parse_args()
    os.environ["CHIRAL_PLATES_CACHE"] = tempfile.mkdtemp(prefix="chiral-plates-bench-")
    from fem import eigen_study, plate_operators
    from meshes import load_mesh

    rows = []
    for name in args.presets:
        tm = load_mesh(name)
        t0 = time.perf_counter()
        fresh = plate_operators(tm)              # assembles and stores
        assembly_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        cached = plate_operators(tm)             # loads
        load_s = time.perf_counter() - t0
        res = eigen_study(tm, n=6, operators=cached)
        row = {"preset": name, "triangles": tm.n_triangles, "dofs": fresh.n_dofs,
               "free_dofs": fresh.n_free, "assembly_s": round(assembly_s, 3),
               "cache_load_s": round(load_s, 4), "cache_speedup": round(assembly_s / load_s, 1),
               "eigen_solve_s": round(res.solve_s, 3),
               "omega0_rad_per_us": res.omega_rad_per_us[0],
               "omega1_over_omega0": res.omega_rad_per_us[1] / res.omega_rad_per_us[0]}
        rows.append(row)
        print(f"{name:7s} {row['triangles']:6d} tri {row['dofs']:6d} dofs  assembly "
              f"{assembly_s:6.2f} s (cache {load_s:.3f} s)  eigen {res.solve_s:6.2f} s  "
              f"ω0 = {row['omega0_rad_per_us']:.6f} rad/µs", flush=True)
    print(json.dumps({"benchmark": "modes",
                      "sparse_solver": backend_name(), "presets": rows}))


if __name__ == "__main__":
    main()
