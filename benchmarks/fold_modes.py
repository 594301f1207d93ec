"""Which modes move the non-chiral fold: the modal model on the lowest ``--base`` modes
plus the modes whose frequency lies in ``--window`` (in units of ω1, the pumped pair's),
chosen from the lowest ``--eigen-modes``, its non-chiral branch followed from δ′ = 0.2
down through its fold (`coarse`, Q = 100 unless given; docs/maps.md, "The full plate against the
modal model at the non-chiral fold"). The window 4.75–5.19 holds the modes that the
orbit's 5th harmonic (5ω1) drives near resonance, above any basis of ≤ 80 lowest modes
on `coarse`. One JSON line last.

    OMP_NUM_THREADS=1 python benchmarks/fold_modes.py [--base 34] [--window 4.75 5.19]
        [--eigen-modes 110] [--mesh coarse] [--q-factor 100] [--to 0.13]
"""
import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main() -> None:
    from dynamics.orbit_branches import continuation_between
    from fem.modal import modal_model
    from studies.families import modal_family_on

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="coarse")
    ap.add_argument("--base", type=int, default=34, help="the lowest modes kept")
    ap.add_argument("--window", type=float, nargs=2, default=[4.75, 5.19],
                    help="ω/ω1 of the higher modes kept (none: --window 0 0)")
    ap.add_argument("--eigen-modes", type=int, default=110, help="modes computed to choose from")
    ap.add_argument("--q-factor", type=float, default=100.0)
    ap.add_argument("--to", type=float, default=0.13, help="δ′ below the fold")
    args = ap.parse_args()
    t0 = time.perf_counter()
    model = modal_model(args.mesh, 0.2, args.eigen_modes, args.q_factor)
    ratio = np.sqrt(np.diag(model.k0)) / np.sqrt(model.k0[1, 1])
    lo, hi = args.window
    keep = list(range(args.base)) + [i for i in range(args.base, args.eigen_modes)
                                     if lo < ratio[i] < hi]
    if keep[-1] == args.eigen_modes - 1:
        sys.exit("the window reaches the last computed mode (its pair may be cut): "
                 "give more --eigen-modes")
    family = modal_family_on(model.restricted(keep), "non-chiral")
    curve = continuation_between(family, 0.2, args.to)
    print(json.dumps({"benchmark": "fold_modes", "mesh": args.mesh, "q_factor": args.q_factor,
                      "modes": keep, "omega_over_omega1": [round(float(ratio[i]), 4) for i in keep],
                      "non_chiral_folds": curve["folds"], "points": len(curve["rows"]),
                      "wall_s": round(time.perf_counter() - t0, 1)}))


if __name__ == "__main__":
    main()
