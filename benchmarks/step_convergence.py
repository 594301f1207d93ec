"""Time-step study of the steady amplitude, the plate's integrators on its modal system.

The integrators of the full transient (generalized-α at each ``--rho-inf``; ρ∞ = 1 is the
trapezoidal rule), pumped at twice their discrete ω1 (corrected) and at 2ω1, integrate
the ``--modes``-mode modal model of ``--mesh`` (δ′ = 0.1, ccw start at 1 nm, 40 µs);
DOP853 on the same system is the Δt → 0 reference. 34 modes (the default) include
mode 33, the singlet at 1.007·3ω1 that the third harmonic of the chiral state drives
nearly resonantly: its discrete frequency error is what makes the full run converge
slowly in Δt (docs/transient.md). One JSON line last.
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dynamics.linsolve import backend_name  # noqa: E402


def steady(integ, model, q0, v0, omega1, steps, duration, gamma):
    from dynamics.linsolve import Factorized
    from dynamics.integrators import hermite
    from dynamics.readouts import steady_amplitudes

    dt = 2 * np.pi / omega1 / steps
    p = model.with_pump(gamma_rad_per_us=gamma)
    factor = Factorized(integ.step_matrix(p, q0, 0.0, dt)).solve
    st = integ.init(p, q0, v0, 0.0, lambda b: b)
    t_out = np.arange(0.0, duration + 1e-9, 0.01)
    w = np.zeros((3, len(t_out)))
    for _ in range(int(np.ceil(duration / dt))):
        new = integ.step(p, st, dt, factor, tol=1e-10, max_iterations=50)
        sel = np.flatnonzero((t_out > st.t) & (t_out <= new.t + 1e-12))
        if len(sel):
            w[:, sel] = 1e3 * hermite(st.t, new.t, model.probe @ st.x, model.probe @ st.v,
                                      model.probe @ new.x, model.probe @ new.v, t_out[sel])
        st = new
    return float(np.mean(steady_amplitudes(t_out, w)))


def main():
    from dynamics.integrators import GeneralizedAlpha, discrete_frequency
    from fem.config import SimulationConfig
    from fem.modal import ModalModel, simulate_modal
    from fem.simulation import Simulation

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="coarse")
    ap.add_argument("--steps", type=int, nargs="+", default=[25, 50, 100])
    ap.add_argument("--duration-us", type=float, default=40.0)
    ap.add_argument("--modes", type=int, default=34)
    ap.add_argument("--rho-inf", type=float, nargs="+", default=[0.9])
    ap.add_argument("--no-uncorrected", action="store_true", help="skip the 2ω1 pump rows")
    args = ap.parse_args()
    cfg = SimulationConfig(mesh=args.mesh, delta_prime=0.1, duration_us=args.duration_us,
                           initial="ccw", initial_amplitude_nm=1.0, frequency_correction=False)
    sim = Simulation(cfg)
    reference = float(np.mean(simulate_modal(cfg, n_modes=args.modes, progress=False, sim=sim)
                              .meta["results"]["steady_amplitude_nm"]))
    print(f"DOP853 reference ({args.modes} modes): {reference:.5f} nm", flush=True)
    model = ModalModel(sim, args.modes)
    q0, v0 = model.project(*sim.initial_state())
    rows = []
    for rho in args.rho_inf:
        name, integ = f"generalized-alpha {rho:g}", GeneralizedAlpha(rho)
        for corrected in (True,) if args.no_uncorrected else (True, False):
            for n in args.steps:
                dt = 2 * np.pi / sim.omega1 / n
                gamma = 2 * (discrete_frequency(integ, sim.omega1, dt) if corrected else sim.omega1)
                a = steady(integ, model, q0, v0, sim.omega1, n, args.duration_us, gamma)
                rows.append({"method": name, "corrected": corrected, "steps_per_period": n,
                             "amplitude_nm": a, "relative_error": a / reference - 1})
                print(f"{name:22s} corrected={corrected!s:5s} N={n:4d}: {a:.5f} nm "
                      f"({100 * (a / reference - 1):+.3f} %)", flush=True)
    print(json.dumps({"benchmark": "step_convergence",
                      "sparse_solver": backend_name(), "mesh": args.mesh, "modes": args.modes,
                      "reference_nm": reference, "rows": rows}))


if __name__ == "__main__":
    main()
