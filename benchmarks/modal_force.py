"""The modal model's hot path (fem/quartic.py), each against what it replaced, on the same
quartic and the same q in the same run, agreeing to round-off: one stretching force
∂U_nl/∂q, the symmetric dsymv on the full quartic against the packed dspmv; one Jacobian
(what the shooting's variational flow evaluates at every stage), one dsymv on the tangent
quartic T = 2A + 4B against Dᵀ A D + 2S with D = ∂(pair products)/∂q sparse; one first-order right-hand side of a modal
transient, compiled (fem/modal_rhs.py) against the numpy one (``ModalModel.rhs``), per
call and over a whole δ′ = 0.2 run of ``--run-us`` from the ccw start (DOP853 as
simulate_modal integrates it). One JSON line last.

    python benchmarks/modal_force.py [--mesh coarse] [--modes 34] [--run-us 30]
"""
import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def per_call_us(f, calls: int) -> float:
    """Wall time of one call of ``f`` (µs), best of three batches."""
    f()
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(calls):
            f()
        best = min(best, (time.perf_counter() - t0) / calls)
    return best * 1e6


def whole_runs(mesh: str, modes: int, duration_us: float):
    """({compiled, numpy}: wall s, {…}: end state) of one δ′ = 0.2 modal run from the ccw
    start, integrated as ``fem.modal`` does (DOP853, rtol 1e-7) with each right-hand side."""
    from scipy.integrate import solve_ivp

    from fem.config import SimulationConfig
    from fem.modal import ModalModel, modal_simulation
    from fem.modal_rhs import compiled_rhs

    sim = modal_simulation(SimulationConfig(mesh=mesh, delta_prime=0.2, initial="ccw",
                                            prewarp_modes=0, frequency_correction=False))
    model = ModalModel(sim, modes)
    z0 = np.concatenate(model.project(*sim.initial_state()))
    rtol, scale = 1e-7, np.abs(z0[:model.n]).max()
    walls, ends = {}, {}
    for name, rhs in (("compiled", compiled_rhs(model)), ("numpy", model.rhs)):
        rhs(0.0, z0)
        t0 = time.perf_counter()
        sol = solve_ivp(rhs, (0.0, duration_us), z0, method="DOP853", rtol=rtol,
                        atol=rtol * scale * 1e-3)
        walls[name], ends[name] = time.perf_counter() - t0, sol.y[:, -1]
    return walls, ends


def main():
    from scipy.linalg.blas import dspmv

    from fem.modal import DEFAULT_MODES, modal_model

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="coarse")
    ap.add_argument("--modes", type=int, default=DEFAULT_MODES)
    ap.add_argument("--calls", type=int, default=3000)
    ap.add_argument("--run-us", type=float, default=30.0)
    args = ap.parse_args()
    from fem.modal_rhs import compiled_rhs

    model = modal_model(args.mesh, 0.1, args.modes)
    quartic = model.stretch
    q = np.random.default_rng(0).standard_normal(quartic.n) * 1e-3
    packed = quartic.matrix[np.tril_indices(len(quartic.pairs))]

    def packed_force():
        s = dspmv(len(quartic.pairs), 1.0, packed, quartic.pair_products(q))
        return 2 * (s[quartic.index] @ q)

    def sparse_jacobian():
        from scipy import sparse
        pp = quartic.pair_products(q)
        s = quartic.matrix @ pp
        rows = np.arange(len(quartic.pairs))
        left, right, w = quartic._left, quartic._right, quartic.weight
        d = sparse.csr_matrix((np.concatenate([w * q[right], w * q[left]]),
                               (np.tile(rows, 2), np.concatenate([left, right]))),
                              shape=(len(quartic.pairs), quartic.n))
        return np.asarray(d.T @ (d.T @ quartic.matrix).T) + 2 * s[quartic.index]

    jac_us = per_call_us(lambda: quartic.jacobian(q), args.calls // 10)
    jac_old_us = per_call_us(sparse_jacobian, args.calls // 10)
    j_new, j_old = quartic.jacobian(q), sparse_jacobian()
    new_us = per_call_us(lambda: quartic.force(q), args.calls)
    old_us = per_call_us(packed_force, args.calls)
    f_new, f_old = quartic.force(q), packed_force()
    z = np.concatenate([q, 30 * q])
    rhs = compiled_rhs(model)
    rhs_us = per_call_us(lambda: rhs(0.3, z), args.calls)
    numpy_rhs_us = per_call_us(lambda: model.rhs(0.3, z), args.calls)
    r_new, r_old = rhs(0.3, z), model.rhs(0.3, z)
    run_s, ends = whole_runs(args.mesh, args.modes, args.run_us)
    out = {"benchmark": "modal_force", "mesh": args.mesh, "modes": quartic.n,
           "pairs": len(quartic.pairs), "dsymv_us": round(new_us, 1),
           "packed_dspmv_us": round(old_us, 1), "speedup": round(old_us / new_us, 2),
           "max_rel_difference": float(np.abs(f_new - f_old).max() / np.abs(f_old).max()),
           "jacobian_us": round(jac_us, 1), "sparse_jacobian_us": round(jac_old_us, 1),
           "jacobian_speedup": round(jac_old_us / jac_us, 2),
           "jacobian_max_rel_difference": float(np.abs(j_new - j_old).max()
                                                / np.abs(j_old).max()),
           "compiled_rhs_us": round(rhs_us, 1), "numpy_rhs_us": round(numpy_rhs_us, 1),
           "rhs_speedup": round(numpy_rhs_us / rhs_us, 2),
           "rhs_max_rel_difference": float(np.abs(r_new - r_old).max() / np.abs(r_old).max()),
           "run_us": args.run_us, "compiled_run_s": round(run_s["compiled"], 2),
           "numpy_run_s": round(run_s["numpy"], 2),
           "run_speedup": round(run_s["numpy"] / run_s["compiled"], 2),
           "run_end_max_rel_difference": float(np.abs(ends["compiled"] - ends["numpy"]).max()
                                               / np.abs(ends["numpy"]).max())}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
