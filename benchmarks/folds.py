"""A fold curve of the modal plate in two parameters: the upper fold of the chiral 1:3
loop on ``paper`` (δ′ ≈ 0.220 at Q = 100) followed in Q over 50 … 150
(:func:`dynamics.fold_curves.fold_curve`, minimally augmented, docs/maps.md), its cost a
point, and at six of its points the fold found independently by a one-parameter
continuation in δ′ at that Q (shooting and pseudo-arclength only, the parabola through
the points at the turn), started beside it on the side where the fold's orbits are
(``benchmarks/map_curves.py``'s check). One JSON line last.

    python benchmarks/folds.py [--mesh paper] [--points 50]
"""
import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from map_curves import one_parameter_fold  # noqa: E402  (the map's check, both sides)


def main() -> None:
    from dynamics.continuation import ContinuationSettings
    from dynamics.fold_curves import fold_curve
    from dynamics.orbit_branches import continuation
    from fem.modal import modal_model
    from reduction.starts import modal_family

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="paper")
    ap.add_argument("--points", type=int, default=50)
    args = ap.parse_args()
    family = modal_family(modal_model(args.mesh, 0.2))
    t0 = time.perf_counter()
    branch = continuation(family, 0.235)
    k = int(np.argmax([r["parameter"] for r in branch["rows"]]))
    t_branch = time.perf_counter() - t0
    # steps of 0.02: the curve over Q = 50 … 150 in ~50 points
    settings = ContinuationSettings(step=0.02, max_points=args.points)
    curve = fold_curve(family, "q-factor", branch["states"][k], branch["rows"][k]["parameter"],
                       (50.0, 150.0), (0.02, 0.3), settings)
    n = len(curve["points"])
    misses = []
    for i in np.linspace(1, n - 2, 6).astype(int):
        p, q = curve["points"][i]
        misses.append({"q_factor": q, "fold_curve_delta_prime": p,
                       "one_parameter_fold": one_parameter_fold(args.mesh, "chiral",
                                                                curve["states"][i], p, q)})
    worst = max(abs(m["fold_curve_delta_prime"] - m["one_parameter_fold"]) for m in misses
                if m["one_parameter_fold"] is not None)
    for m in misses:
        print(m, file=sys.stderr)
    print(json.dumps({"benchmark": "fold_curve", "mesh": args.mesh,
                      "fold_at_q100_delta_prime": branch["folds"],
                      "one_parameter_branch_s": round(t_branch, 1),
                      "curve_points": n, "curve_s": round(curve["wall_s"], 1),
                      "s_per_point": round(curve["wall_s"] / n, 2),
                      "q_span": [curve["points"][0][1], curve["points"][-1][1]],
                      "checked_points": sum(m["one_parameter_fold"] is not None for m in misses),
                      "max_delta_prime_difference": worst,
                      "stop_reason": curve["stop_reason"]}))


if __name__ == "__main__":
    main()
