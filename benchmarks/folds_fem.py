"""The non-chiral branch's fold on the full plate against the modal model's, at several Q:
at each Q the modal non-chiral branch from δ′ = 0.2 down through its fold (the fold the
map's ``non_chiral_fold`` curve follows, docs/maps.md), and the full plate's own branch by
harmonic balance from five modal points before that fold, one point past its own
(:func:`studies.fem_branch.fem_continuation` with ``until_fold``). One JSON line last.

    python benchmarks/folds_fem.py [--mesh paper] [--q-factors 85 100 130] [--floquet-modes 34]
"""
import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main() -> None:
    from dynamics.bounds import NotConverged
    from dynamics.orbits import NoStart
    from studies.fem_branch import fem_continuation

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="paper")
    ap.add_argument("--q-factors", type=float, nargs="+", default=[85.0, 100.0, 130.0])
    ap.add_argument("--points", type=int, default=4,
                    help="modal branch length over the full plate's longest step")
    ap.add_argument("--floquet-modes", type=int, default=34,
                    help="modes of each point's Floquet basis (the fold needs none: the modal "
                         "basis, the cheapest)")
    args = ap.parse_args()
    found = []
    for q in args.q_factors:
        t0 = time.perf_counter()
        try:
            r = fem_continuation(args.mesh, 0.2, 0.12, points=args.points, branch="non-chiral",
                                 q_factor=q, until_fold=True, floquet_modes=args.floquet_modes,
                                 progress=lambda row: print(f"  Q = {q:g}: {row}",
                                                            file=sys.stderr, flush=True))
        except (NotConverged, NoStart) as exc:
            found.append({"q_factor": q, "failed": str(exc)})
            print(found[-1], file=sys.stderr, flush=True)
            continue
        modal, fem = (r["folds"] or [None])[0], (r["fem_folds"] or [None])[0]
        found.append({"q_factor": q, "modal_fold_delta_prime": modal,
                      "fem_fold_delta_prime": fem,
                      "relative_difference": None if None in (modal, fem) else fem / modal - 1,
                      "fem_points": len(r["rows"]), "failed": r["failed"],
                      "wall_s": round(time.perf_counter() - t0, 1)})
        print(found[-1], file=sys.stderr, flush=True)
    done = [f["relative_difference"] for f in found if f.get("relative_difference") is not None]
    print(json.dumps({"benchmark": "non_chiral_fold_fem", "mesh": args.mesh, "folds": found,
                      "max_relative_difference": max(map(abs, done)) if done else None}))


if __name__ == "__main__":
    main()
