"""Modal reduced-order model of the plate: Galerkin on the lowest prestressed modes.

y = Φ q with Φ the lowest N M-orthonormal modes (free coordinates). With the in-plane
field condensed, the stretching energy is an exact quartic in q:

    U_nl(q) = ½ Σ q_l q_m q_n q_p A[(l,m),(n,p)],   A = ∫ E_lm · hC · E_np,

where E_lm = e_lm + ε(u_lm) is the condensed strain of the mode pair (l, m):
e_lm = sym(∇φ_l ⊗ ∇φ_m)/… (so that ½∇w⊗∇w = Σ q_l q_m e_lm) and u_lm the in-plane
response to it (one in-plane solve per pair). The force is the cubic 2 Σ A[(k,m),(n,p)]
q_m q_n q_p. Linear terms project exactly: Ω², the modulation matrices of both prestress
models, Rayleigh damping. Integrated by DOP853 (8th order, adaptive).
"""
from __future__ import annotations

import copy
import dataclasses
import time
from typing import TYPE_CHECKING

import numpy as np
from scipy.integrate import solve_ivp

from dynamics.integrators import NewtonStats, State
from dynamics.periodic import monodromy
from runfiles import RunLock, RunPaths

from .config import SimulationConfig, over_pump
from .modal_operators import modal_operators
from .simulation import Simulation
from .units import BOLTZMANN_FJ_PER_K, NM_PER_UM

if TYPE_CHECKING:
    from .transient import RunResult


DEFAULT_MODES = 34
"""The lowest 34 modes include mode 30, the A1 singlet at 0.970·3ω1 that the third
harmonic of the chiral state drives near resonance (a 1:3 internal resonance, tuned up
by the chiral amplitude): without it the steady amplitude is 0.5 % high at δ′ = 0.1 and
2.4 % at 0.2; with 34/40/50 modes it stays within 0.1 % (docs/modal.md)."""


class ModalModel:
    """q̈ + C q̇ + [Ω² + δ′(cos Γt K_c − sin Γt K_s)] q + f_nl(q) = 0.

    A :class:`dynamics.SecondOrderModel` with M = I: the integrators, the explicit
    first-order form (:func:`dynamics.first_order_rhs`) and the periodic-orbit solvers
    all drive it through ``force`` and ``tangent``.
    """

    def __init__(self, sim: Simulation, n_modes: int = 6, use_cache: bool = True,
                 nonlinear: bool | None = None):
        self.sim, self.n = sim, n_modes
        self.nonlinear = sim.cfg.nonlinear if nonlinear is None else nonlinear
        ops = modal_operators(sim, n_modes, use_cache)
        self.phi = ops.phi
        self.k0, self.kc, self.ks = ops.k0, ops.k_cos, ops.k_sin
        self.rayleigh = sim.cfg.damping(sim.omega1)
        self.c = self.rayleigh.matrix(ops.gram, ops.k0)
        self.probe = ops.probe
        mod = sim.modulation
        self.delta_prime, self.gamma, self.pump_phase = mod.delta_prime, mod.gamma_rad_per_us, \
            mod.phase
        self.stretch = ops.stretching()
        self._mass_phi = ops.mass_phi
        # [K0; δ′K_c; −δ′K_s] stacked: the modulated stiffness force in one product
        self._k3 = np.vstack([self.k0, self.delta_prime * self.kc, -self.delta_prime * self.ks])
        # the model protocol (dynamics.SecondOrderModel)
        self.mass, self.damping = np.eye(n_modes), self.c
        self.mass_damping, self.inertia_correction = None, None
        self.norm_weights = np.ones(n_modes)

    def with_pump(self, delta_prime: float | None = None, gamma_rad_per_us: float | None = None,
                  damping_mass: float | None = None) -> "ModalModel":
        """A copy with another δ′, Γ (the pump phase stays continuous at t = 0) or mass
        damping α_dM (1/µs; the stiffness part β_dK stays); the basis and the quartic are
        shared."""
        new = copy.copy(self)
        mod = self.sim.modulation
        mod = dataclasses.replace(
            mod, delta_prime=mod.delta_prime if delta_prime is None else float(delta_prime),
            gamma_rad_per_us=self.gamma if gamma_rad_per_us is None else float(gamma_rad_per_us))
        new.delta_prime, new.gamma, new.pump_phase = (mod.delta_prime, mod.gamma_rad_per_us,
                                                      mod.phase)
        new._k3 = np.vstack([self.k0, new.delta_prime * self.kc, -new.delta_prime * self.ks])
        if damping_mass is not None:
            new.rayleigh = dataclasses.replace(self.rayleigh, mass_per_us=float(damping_mass))
            new.c = new.damping = new.rayleigh.matrix(np.eye(self.n), self.k0)
        return new

    def restricted(self, modes) -> "ModalModel":
        """The Galerkin model on a subset of its modes (increasing indices; e.g. the
        resonators' three and the singlet ``[0, 1, 2, 30]``): which modes carry an effect,
        measured by dropping the others. Keep whole degenerate pairs for the chiral
        symmetry (:func:`fem.steady.rotation_in_modes` checks it)."""
        modes = [int(i) for i in modes]
        new = copy.copy(self)
        new.stretch = self.stretch.restricted(modes)   # checks the indices
        ix = np.ix_(modes, modes)
        new.n, new.phi, new.probe = len(modes), self.phi[:, modes], self.probe[:, modes]
        new._mass_phi = self._mass_phi[:, modes]
        new.k0, new.kc, new.ks, new.c = self.k0[ix], self.kc[ix], self.ks[ix], self.c[ix]
        new._k3 = np.vstack([new.k0, new.delta_prime * new.kc, -new.delta_prime * new.ks])
        new.mass, new.damping, new.norm_weights = np.eye(new.n), new.c, np.ones(new.n)
        return new

    def stretching_energy(self, q) -> float:
        """U_nl(q) (fJ)."""
        return self.stretch.energy(q)

    def stretching_force(self, q) -> np.ndarray:
        """f_nl(q)."""
        return self.stretch.force(q)

    def stiffness(self, t: float) -> np.ndarray:
        """Ω² + δ′(cos Γt K_c − sin Γt K_s): the modulated linear stiffness at t."""
        g = self.pump_phase(t)
        return self.k0 + self.delta_prime * (np.cos(g) * self.kc - np.sin(g) * self.ks)

    def force(self, q, t: float) -> np.ndarray:
        """K(t) q + f_nl(q)."""
        g = self.pump_phase(t)
        kq = (self._k3 @ q).reshape((3, self.n) + np.shape(q)[1:])   # q may be (n, runs)
        f = kq[0] + np.cos(g) * kq[1] + np.sin(g) * kq[2]
        return f + self.stretch.force(q) if self.nonlinear else f

    def tangent(self, q, t: float) -> np.ndarray:
        """K(t) + ∂f_nl/∂q (exact)."""
        k = self.stiffness(t)
        return k + self.stretch.jacobian(q) if self.nonlinear else k

    def ports(self, drive_shape: str = "centroid"):
        """The region centroids as ports (:class:`dynamics.drive.Ports`): a unit force
        (nN) on region i is a point force at its centroid (``centroid``: the modal force
        Φᵀ cᵢᵀ, cᵢ the centroid probe) or uniform pressure over the region (``region``,
        :func:`fem.loads.region_loads`); w read in nm at each centroid."""
        from dynamics.drive import Ports

        if drive_shape == "centroid":
            loads = self.probe.T
        elif drive_shape == "region":
            from .loads import region_loads

            loads = self.phi.T @ region_loads(self.sim.ops)
        else:
            raise ValueError(f"drive_shape must be centroid or region, not '{drive_shape}'")
        return Ports(np.asarray(loads), np.asarray(self.probe) * NM_PER_UM, "nN", "nm",
                     drive_shape)

    def rhs(self, t, z):
        """ż of z = (q, q̇): the first-order form DOP853 integrates."""
        n = self.n
        q, v = z[:n], z[n:]
        return np.concatenate([v, -(self.c @ v) - self.force(q, t)])

    def project(self, y, v):
        """Modal (q, q̇) of a free-coordinate state (M-orthogonal projection)."""
        return self._mass_phi.T @ y, self._mass_phi.T @ v


def linear_floquet_growth(sim: Simulation, n_modes: int = 6) -> float:
    """Growth rate ln|ρ|max / T of the linear modal system over one pump period T = 2π/Γ."""
    model = ModalModel(sim, n_modes, nonlinear=False)
    period = 2 * np.pi / model.gamma
    rho = np.linalg.eigvals(monodromy(model, 0.0, period))
    return float(np.log(np.abs(rho).max()) / period)


def modal_simulation(cfg: SimulationConfig, sim: Simulation | None = None) -> Simulation:
    """The Simulation a modal run uses: Γ = 2ω1 unless given (the modal model has no
    time-step frequency error), no prewarping; ``sim``'s operators reused where its mesh
    is the run's, and its eigen study where its membrane and prestress are too (a sweep
    over σ0 or the material on one mesh gets each case's own modes)."""
    cfg_pump = cfg if cfg.gamma_rad_per_us is not None else \
        cfg.replace(frequency_correction=False, prewarp_modes=0)
    if sim is None or sim.cfg != cfg_pump:   # a prepared run may pump at a corrected Γ
        mesh = sim is not None and sim.cfg.mesh == cfg.mesh
        modes = mesh and (sim.cfg.material_object(), sim.cfg.sigma0_pa) == \
            (cfg.material_object(), cfg.sigma0_pa)
        sim = Simulation(cfg_pump, modes=sim.modes if modes else None,
                         operators=sim.ops if mesh else None)
    return sim


def simulate_modal(cfg: SimulationConfig, output=None, n_modes: int | None = None,
                   progress: bool = True, sim: Simulation | None = None, rtol: float = 1e-7,
                   use_cache: bool = True) -> RunResult:
    """The transient of ``cfg`` on the modal model (same files and JSON as the full run).

    A continuation of ``cfg.initial_run`` (a full or modal run) projects its end state on
    the basis and spans [t0, t0 + duration_us] with the pump phase continued.
    """
    if n_modes is not None and not 3 <= n_modes <= 200:
        raise ValueError(f"the modal model needs 3 to 200 modes, got {n_modes}")
    paths = RunPaths.from_prefix(output).check_writable() if output is not None else None
    if paths is None:
        return _run_modal(cfg, None, n_modes, sim, rtol, use_cache)
    with RunLock(paths):
        return _run_modal(cfg, paths, n_modes, sim, rtol, use_cache)


def _run_modal(cfg, paths, n_modes, sim, rtol, use_cache) -> RunResult:
    # the run files' module on use: a steady-state command never writes a run
    from .transient import RunResult, run_metadata, sample_times, write_run_files

    t_wall = time.perf_counter()
    sim = modal_simulation(cfg, sim)
    n_modes = n_modes or DEFAULT_MODES
    model = ModalModel(sim, n_modes, use_cache)
    y0, v0 = sim.initial_state()     # a previous run's end: projected on the basis
    q0, qv0 = model.project(y0, v0)
    t0 = sim.t0
    t_out = t0 + sample_times(cfg.duration_us, cfg.output_interval_us)
    sol, ode = _integrate(cfg, model, np.concatenate([q0, qv0]), t0, t_out, rtol,
                          cfg.snapshot_interval_us > 0)
    status = "completed" if sol.success else "failed"
    w = (model.probe @ sol.y[:n_modes]) * NM_PER_UM
    stats = NewtonStats()
    stats.steps = int(sol.nfev)
    meta = run_metadata(sim.cfg, sim, stats, status, "" if sol.success else sol.message,
                        time.perf_counter() - t_wall, sol.t, w)
    meta["model"] = {"kind": "modal", "n_modes": n_modes, **ode,
                     "rhs_evaluations": int(sol.nfev)}
    final = State(float(sol.t[-1]), model.phi @ sol.y[:n_modes, -1],
                  model.phi @ sol.y[n_modes:, -1], None)
    result = RunResult(sol.t, w, meta, final)
    if paths:
        fields = None
        if cfg.snapshot_interval_us > 0 and sol.success:
            t_snap = t0 + sample_times(cfg.duration_us, cfg.snapshot_interval_us)
            vertex = sim.ops.clamp[sim.ops.vertex_dofs] @ model.phi
            fields = (t_snap, (vertex @ sol.sol(t_snap)[:n_modes]) * NM_PER_UM)
        write_run_files(paths, result, sim, fields)
    return result


def _integrate(cfg, model, z0, t0, t_out, rtol, dense):
    """(solution with ``t``, ``y``, ``success``, ``nfev``, ``sol``; the integrator's record)
    of a modal run: DOP853, with the drives added (:class:`dynamics.drive.Driven`), or a
    Langevin splitting (:func:`dynamics.langevin.langevin`) at a temperature."""
    from types import SimpleNamespace

    from dynamics.drive import Driven
    from dynamics.protocol import first_order_rhs

    drives = cfg.drive_list()
    driven = Driven(model, drives, model.ports().loads) if drives else model
    if cfg.temperature_k > 0:
        from dynamics.langevin import langevin, output_step

        interval = cfg.output_interval_us
        step = output_step(interval, cfg.steps_per_period, model.sim.omega1)
        z = langevin(driven, z0, t_out, BOLTZMANN_FJ_PER_K * cfg.temperature_k, step,
                     model.k0, cfg.seed, t0)
        sol = SimpleNamespace(t=t_out, y=z, success=True, nfev=len(t_out) * round(interval / step),
                              message="", sol=None)
        return sol, {"ode": "langevin-splitting", "step_us": step,
                     "temperature_k": cfg.temperature_k, "seed": cfg.seed}
    scale = max(np.abs(z0[:model.n]).max(), 1e-30)
    if drives:
        rhs = first_order_rhs(driven)
    elif model.nonlinear:
        from .modal_rhs import compiled_rhs

        rhs = compiled_rhs(model)
    else:
        rhs = model.rhs
    sol = solve_ivp(rhs, (t0, t_out[-1]), z0, method="DOP853", t_eval=t_out, rtol=rtol,
                    atol=rtol * scale * 1e-3, dense_output=dense)
    return sol, {"ode": "DOP853", "rtol": rtol}


def modal_model(mesh: str, delta_prime: float, modes: int | None = None,
                q_factor: float | None = None, gamma_rad_per_us: float | None = None,
                plate: dict | None = None) -> ModalModel:
    """The modal model of ``mesh`` at δ′ (:data:`DEFAULT_MODES` modes unless given),
    pumped at 2ω1 (times a device's ``detuning``) unless ``gamma_rad_per_us`` is given;
    Q = 100 unless given; ``plate``:
    further :class:`SimulationConfig` fields of the plate (``material``, ``sigma0_pa``,
    ``prestress_model``, ``stiffness_damping_us``: a device's, :mod:`fem.device`)."""
    values = {**(plate or {}), "mesh": mesh, "delta_prime": delta_prime, "prewarp_modes": 0,
              "frequency_correction": False}
    if q_factor is not None:
        values["q_factor"] = q_factor
    values = over_pump(values, {"gamma_rad_per_us": gamma_rad_per_us})   # over a device's
    return ModalModel(modal_simulation(SimulationConfig.from_dict(values)), modes or DEFAULT_MODES)
