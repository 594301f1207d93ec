"""Every curve of the modal plate's (δ′, Q) map checked at six of its points against the
one-parameter answer at that Q: a fold curve's point against the fold that a short
continuation in δ′ finds (started beside it from the curve's own orbit, the parabola
through the points at the turn), the threshold curve's against the tongue's bisection of
the linear model's max|ρ| = 1 (:func:`studies.tongues.zero_state_threshold`), a torus
curve's against a bisection in δ′ of the chiral orbit's max|μ| − 1. The curves
are the map's own (:class:`studies.maps.StateMap`, as ``chiral-plates map`` follows
them). One JSON line last.

    python benchmarks/map_curves.py [--mesh paper] [--y-range 50 150] [--checks 6]
"""
import argparse
import json
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

HALF_WIDTH = 0.004
"""The one-parameter check's branch runs δ′ ± this around the curve's point."""


def one_parameter_fold(mesh, branch, state, p, q):
    """The fold of ``branch`` near (state, δ′ = p) at Q = q, by continuation in δ′ alone."""
    from dynamics.orbit_branches import continuation
    from fem.modal import modal_model
    from fem.steady import ModalFamily

    from dynamics.bounds import NotConverged

    # a fold where δ′ has a maximum has its orbits below it, one at a minimum above it
    for a, b in ((p - HALF_WIDTH, p + HALF_WIDTH), (p + HALF_WIDTH, p - HALF_WIDTH)):
        near = ModalFamily(modal_model(mesh, a, q_factor=q), np.asarray(state), "delta-prime",
                           branch)
        try:
            folds = continuation(near, b, bounds=(p - HALF_WIDTH, p + HALF_WIDTH))["folds"]
        except (NotConverged, ValueError):         # no orbit on this side of the fold
            continue
        return min(folds, key=lambda f: abs(f - p)) if folds else None
    return None


def one_parameter_torus(mesh, state, p, q):
    """The Neimark–Sacker point near δ′ = p at Q = q: a bisection in δ′ alone of the
    chiral orbit's max|μ| − 1 (None where it does not change sign over p ± HALF_WIDTH)."""
    from scipy.optimize import brentq

    from fem.modal import modal_model
    from fem.steady import ModalFamily

    guess = [np.asarray(state)]

    def excess(d):
        family = ModalFamily(modal_model(mesh, d, q_factor=q), guess[0])
        orbit = family.solve()
        guess[0] = orbit.z0
        return float(np.abs(family.stability(orbit)[1]).max() - 1)
    a, b = p - HALF_WIDTH / 4, p + HALF_WIDTH / 4
    return brentq(excess, a, b, xtol=1e-9) if excess(a) * excess(b) < 0 else None


def main() -> None:
    from fem.modal import modal_model
    from studies.mapflow import ModalFamilies
    from studies.maps import StateMap
    from studies.tongues import zero_state_threshold

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="paper")
    ap.add_argument("--x-range", type=float, nargs=2, default=[0.02, 0.3])
    ap.add_argument("--y-range", type=float, nargs=2, default=[50.0, 150.0])
    ap.add_argument("--checks", type=int, default=6)
    args = ap.parse_args()
    t0 = time.perf_counter()
    plate = SimpleNamespace(mesh=args.mesh, modes=None, q_factor=None, plate=None)
    m = StateMap(ModalFamilies(plate, "q-factor", 100.0), "q-factor", args.x_range,
                 args.y_range, progress=lambda text: print(text, file=sys.stderr, flush=True))
    m.chiral()
    m.non_chiral()
    t_curves = time.perf_counter() - t0
    checks = {}
    for name, curve in m.curves.items():
        pts, n = curve["points"], len(curve["points"])
        rows = []
        for i in sorted(set(np.linspace(1, n - 2, args.checks).astype(int))):
            p, q = pts[i]
            if name.startswith("torus"):
                other = one_parameter_torus(args.mesh, curve["states"][i], p, q)
            elif name == "threshold":
                other = zero_state_threshold(modal_model(args.mesh, p, q_factor=q)
                                             )["threshold_delta_prime"]
            else:
                branch = "non-chiral" if name.startswith("non_chiral") else "chiral"
                other = one_parameter_fold(args.mesh, branch, curve["states"][i], p, q)
            rows.append({"q_factor": q, "curve_delta_prime": p, "one_parameter": other,
                         "difference": None if other is None else abs(other - p)})
            print(name, rows[-1], file=sys.stderr, flush=True)
        found = [r["difference"] for r in rows if r["difference"] is not None]
        checks[name] = {"points": n, "checked": len(found),
                        "max_difference": max(found) if found else None, "rows": rows}
    print(json.dumps({"benchmark": "map_curves", "mesh": args.mesh,
                      "curves_s": round(t_curves, 1),
                      "wall_s": round(time.perf_counter() - t0, 1), "missing": m.missing,
                      "max_difference": {k: c["max_difference"] for k, c in checks.items()},
                      "checked": {k: c["checked"] for k, c in checks.items()},
                      "checks": checks}))


if __name__ == "__main__":
    main()
