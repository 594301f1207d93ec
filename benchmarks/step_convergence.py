"""Time-step study of the steady amplitude, the plate's integrators on its modal system.

The integrators of the full transient (generalized-α ρ∞ = 0.8 and the trapezoidal rule,
pump at twice their discrete ω1, or at 2ω1 with ``--no-correction``) integrate the
6-mode modal model of ``--mesh`` (δ′ = 0.1, ccw start at 1 nm, 40 µs); DOP853 on the
same system is the Δt → 0 reference. This separates the integrator's own error from
anything the mesh's stiff modes add in the full run. One JSON line last.
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np
from scipy import sparse

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


class ModalProblem:
    """The modal model in the integrators' interface (M = I)."""

    def __init__(self, model, gamma):
        self.m, self.gamma = model, gamma
        self.mass = sparse.identity(model.n, format="csr")
        self.damping = sparse.csr_matrix(model.c)
        self.mass_damping = None

    def force(self, q, t):
        g, m = self.gamma * t, self.m
        return (m.k0 + m.delta_prime * (np.cos(g) * m.kc - np.sin(g) * m.ks)) @ q \
            + m.stretching_force(q)

    def tangent(self, q, t):
        return sparse.csr_matrix(self.m.k0)


def steady(integ, model, q0, v0, omega1, steps, duration, gamma):
    from fem.linsolve import Factorized
    from fem.probes import hermite, steady_amplitudes

    dt = 2 * np.pi / omega1 / steps
    p = ModalProblem(model, gamma)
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
    from fem.integrators import GeneralizedAlpha, Newmark, discrete_frequency
    from fem.modal import ModalModel, simulate_modal
    from fem.transient import Simulation, SimulationConfig

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="coarse")
    ap.add_argument("--steps", type=int, nargs="+", default=[20, 40, 80, 160])
    ap.add_argument("--duration-us", type=float, default=40.0)
    args = ap.parse_args()
    cfg = SimulationConfig(mesh=args.mesh, delta_prime=0.1, duration_us=args.duration_us,
                           initial="ccw", initial_amplitude_nm=1.0, frequency_correction=False)
    sim = Simulation(cfg)
    reference = float(np.mean(simulate_modal(cfg, n_modes=6, progress=False, sim=sim)
                              .meta["results"]["steady_amplitude_nm"]))
    model = ModalModel(sim, 6)
    q0, v0 = model.project(*sim.initial_state())
    rows = []
    for name, integ in (("generalized-alpha", GeneralizedAlpha(0.8)), ("trapezoidal", Newmark())):
        for corrected in (True, False):
            for n in args.steps:
                dt = 2 * np.pi / sim.omega1 / n
                gamma = 2 * (discrete_frequency(integ, sim.omega1, dt) if corrected else sim.omega1)
                a = steady(integ, model, q0, v0, sim.omega1, n, args.duration_us, gamma)
                rows.append({"method": name, "corrected": corrected, "steps_per_period": n,
                             "amplitude_nm": a, "relative_error": a / reference - 1})
                print(f"{name:18s} corrected={corrected!s:5s} N={n:4d}: {a:.5f} nm "
                      f"({100 * (a / reference - 1):+.3f} %)", flush=True)
    print(json.dumps({"benchmark": "step_convergence", "mesh": args.mesh,
                      "reference_nm": reference, "rows": rows}))


if __name__ == "__main__":
    main()
