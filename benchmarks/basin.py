"""One basin indicator evaluation f_I(p): 300 trajectories to t = 2000 (app:basin).

Ensemble (compiled RK45, all trajectories in one call) against a loop of scipy's
solve_ivp (RK45, rtol 1e-6, atol 1e-9, as in the paper) timed on a subsample of the
same initial states in the same run; the scipy time is scaled to all 300. Also checks
that the per-trajectory verdicts (converged to r* or not) agree. One JSON line last.

    python benchmarks/basin.py [--p 0.5] [--k 1.0] [--subsample 6]
"""
import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dynamics.linsolve import backend_name  # noqa: E402


def main():
    from scipy.integrate import solve_ivp

    from reduced.averaging import fixed_point_amplitude
    from reduced.basin import BasinSettings, attractor_point, converged, sphere_points
    from reduced.ensemble import integrate_ensemble, uniform_times
    from reduced.model import TrimerParams, trimer_rhs

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--p", type=float, default=2.0,
                    help="sphere radius (2.0: outside the k = 1 basin, so some escape)")
    ap.add_argument("--k", type=float, default=1.0)
    ap.add_argument("--subsample", type=int, default=6, help="trajectories timed with scipy")
    args = ap.parse_args()
    params = TrimerParams(epsilon=0.06, delta=0.6, k=args.k)
    s = BasinSettings()
    y0 = sphere_points(attractor_point(params), args.p, s.n_points, np.random.default_rng(0))
    integrate_ensemble(y0[:2], params, (0, 1.0), [0.0, 1.0])   # compile outside the timing
    t0 = time.perf_counter()
    ok = converged(params, y0, s)
    ensemble_s = time.perf_counter() - t0

    r_star = fixed_point_amplitude(params)
    t_eval = uniform_times(s.t_end - s.window, s.t_end, s.sample_dt)
    # time scipy on both kinds of trajectory where the sphere has both, so the verdict check bites
    good, bad = np.flatnonzero(ok), np.flatnonzero(~ok)
    half = min(len(bad), args.subsample // 2)
    idx = np.concatenate([bad[:half], good[:args.subsample - half]])
    t0 = time.perf_counter()
    verdicts = []
    for i in idx:
        sol = solve_ivp(trimer_rhs, (0, s.t_end), y0[i], t_eval=t_eval, args=(params,),
                        rtol=s.rtol, atol=s.atol)
        amp = sol.y[:3].max(axis=1)
        verdicts.append(bool(np.all(np.abs(amp - r_star) <= s.tolerance)))
    scipy_s = (time.perf_counter() - t0) * s.n_points / len(idx)
    agree = bool(np.array_equal(np.array(verdicts), ok[idx]))
    print(f"ensemble: {s.n_points} trajectories to t = {s.t_end:g} in {ensemble_s:.2f} s; "
          f"scipy loop (from {len(idx)}): {scipy_s:.0f} s; speed-up {scipy_s / ensemble_s:.0f}x; "
          f"verdicts agree: {agree}; f_I({args.p}) = {int(not ok.all())}")
    print(json.dumps({"benchmark": "basin",
                      "sparse_solver": backend_name(), "n_trajectories": s.n_points, "t_end": s.t_end,
                      "p": args.p, "k": args.k, "ensemble_s": round(ensemble_s, 3),
                      "scipy_estimated_s": round(scipy_s, 1), "scipy_subsample": len(idx),
                      "speedup": round(scipy_s / ensemble_s, 1), "verdicts_agree": agree,
                      "indicator": int(not ok.all())}))


if __name__ == "__main__":
    main()
