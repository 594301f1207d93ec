"""The full plate's steady state by harmonic balance, started from the modal orbit lifted
to the mesh, read out beside the modal answer (docs/steady_fem.md): the workflow behind
``chiral-plates steady --model fem``, and the orbit written as a run set."""
from __future__ import annotations

import time

import numpy as np

from .families import modal_family_on


def modal_orbit(model, branch: str = "chiral"):
    """The modal model's steady orbit on ``branch`` (chiral: from the a-priori averaged fixed
    point; non-chiral: from the end of a modal transient from mode 1)."""
    return modal_family_on(model, branch).solve()


def _singlet_coordinates(model, coefficients, harmonic_index: int, plate) -> np.ndarray:
    """|modal coordinate| (nm·µm, modes of unit ∫φ² dA) of one harmonic on each mode of
    ``model``'s basis: φᵀ M w / √(ρh)."""
    c = coefficients[:, 2 * harmonic_index: 2 * harmonic_index + 2]
    q = model.phi.T @ (plate.operators.mass @ c) / np.sqrt(plate.material.areal_density)
    return np.hypot(q[:, 0], q[:, 1]) * 1e3


def fem_orbit_readout(family, orbit, model=None, modal=None) -> dict:
    """The full plate's orbit read out by its family (:meth:`fem.plate_family.PlateFamily.readout`:
    true maxima over the period, phase steps, ω and 3ω at the centroids), plus the
    transients' read-out of the same motion (refined peaks of 0.01 µs samples), the
    amplitude of each kept harmonic at the centroids and, given the modal ``model`` and its
    ``modal`` orbit, the 3ω content on the modes beside the modal one."""
    from dynamics.readouts import steady_amplitudes
    from fem.units import NM_PER_UM

    p = orbit.problem
    plate, period = p.plate, p.basis.period
    t = np.linspace(0.0, period, 4096, endpoint=False)
    tr = np.arange(0.0, 30 * period, 0.01)
    out = family.readout(orbit).to_dict()
    out.update(amplitude_nm_transient_readout=steady_amplitudes(
                   tr, orbit.centroid_traces_nm(tr), fraction=1.0),
               harmonics=list(p.basis.harmonics),
               harmonics_nm={str(h): v for h, v in orbit.centroid_harmonics_nm().items()})
    if model is not None and modal is not None and 3 in p.basis.harmonics:
        q = modal.sample(modal.problem.t0 + t)[: model.n]          # one flow of the modal orbit
        third = p.basis.harmonics.index(3)
        e = p.basis.values(modal.problem.t0 + t)[:, 2 * third: 2 * third + 2]
        cm, *_ = np.linalg.lstsq(e, ((model.probe @ q) * NM_PER_UM).T, rcond=None)
        # the modal orbit's 3ω on each mode: its own coordinates (Φ is M-orthonormal), on
        # modes of unit ∫φ² dA like the full plate's below
        cq, *_ = np.linalg.lstsq(e, q.T, rcond=None)
        modal_q = np.hypot(*cq) / np.sqrt(plate.material.areal_density) * 1e3
        fem_q = _singlet_coordinates(model, orbit.coefficients, third, plate)
        w_ratio = np.sqrt(np.diag(model.k0)) / (3 * p.basis.omega)     # Φ: eigenmodes of K0
        top = np.argsort(-fem_q)[:3]
        out["third_harmonic"] = {
            "fem_nm": out["harmonics_nm"]["3"], "modal_nm": np.hypot(*cm).tolist(),
            "modes": [{"mode": int(k), "omega_over_3omega": float(w_ratio[k]),
                       "fem_nm_um": float(fem_q[k]), "modal_nm_um": float(modal_q[k])}
                      for k in top]}
    return out


def fem_steady(mesh: str, delta_prime: float, branch: str = "chiral", harmonics=None,
               q_factor: float | None = None, gamma_rad_per_us: float | None = None,
               modes: int | None = None, progress=None, plate: dict | None = None) -> dict:
    """The full plate's steady state by harmonic balance (docs/steady_fem.md), as the
    ``steady --model fem`` JSON: started from the modal orbit (``modes`` modes,
    :data:`fem.modal.DEFAULT_MODES` by default) lifted to the mesh; Floquet multipliers of
    the plate linearised about it on the modal basis; the modal answer beside it. ``plate``:
    the plate's further fields (a device's, :func:`fem.modal.modal_model`)."""
    from fem.harmonic_balance import HARMONICS
    from fem.modal import modal_model
    from fem.plate_family import PlateFamily
    from fem.steady import orbit_readout

    t_wall = time.perf_counter()
    model = modal_model(mesh, delta_prime, modes, q_factor, gamma_rad_per_us, plate=plate)
    modal = modal_orbit(model, branch)
    modal_read = orbit_readout(modal, model)
    family = PlateFamily.of_modal(modal, HARMONICS if harmonics is None else harmonics,
                                  progress=progress)
    problem = family.problem()
    t_solve = time.perf_counter()
    orbit = family.solve()
    solve_s = time.perf_counter() - t_solve
    stable, mu = family.stability(orbit)
    out = fem_orbit_readout(family, orbit, model, modal)
    out.update(floquet_multipliers_abs=[float(a) for a in np.abs(mu[:6])],
               stable=stable, floquet_basis_modes=model.n,
               period_us=problem.basis.period, iterations=orbit.iterations,
               krylov_iterations=orbit.krylov_iterations,
               preconditioners=orbit.preconditioners, residual=orbit.residual,
               unknowns=problem.size, samples_per_half_period=problem.basis.samples,
               modal_amplitude_nm=list(modal_read.amplitude_nm),
               modal_stable=modal.stable, solve_s=solve_s,
               wall_s=time.perf_counter() - t_wall)
    out["_orbit"] = orbit
    return out


def write_orbit_run(prefix, orbit, readout: dict, periods: int = 10) -> list[str]:
    """The orbit as a run set at ``prefix``: ``periods`` periods of centroid traces at
    0.01 µs from t = 0, and the orbit's state at t = 0 as the end state (with ÿ), so that
    ``simulate --initial-run PREFIX`` continues it (same pump phase, time 0)."""
    from runfiles import EndState, RunPaths, RunRecord, write_run

    p = orbit.problem
    plate = p.plate
    t = np.arange(0.0, periods * p.basis.period, 0.01)
    w = orbit.centroid_traces_nm(t)
    y, v, a = orbit.state(0.0)
    key = plate.ops.trimesh.key
    meta = {"source": "steady --model fem (harmonic balance)",
            "results": {k: readout[k] for k in ("amplitude_nm", "phase_steps_rad", "harmonics",
                                                "harmonics_nm", "stable", "residual")},
            "gamma_rad_per_us": plate.modulation.gamma_rad_per_us,
            "delta_prime": plate.modulation.delta_prime}
    paths = RunPaths.from_prefix(prefix)
    write_run(paths, RunRecord(t, w, meta, EndState(0.0, y, v, a, plate.modulation.phase(0.0),
                                                    key)))
    return [str(f) for f in paths.outputs()]
