"""The nonlinear transient study: a modulated von Kármán trimer plate, traced at the centroids.

One serialisable :class:`SimulationConfig` describes a run; :func:`simulate` performs
it, writing ``RUN.npz`` (``time_us``, ``w_nm`` (3, m), the final state), ``RUN.csv``
(``time_us,w0_nm,w1_nm,w2_nm``) and ``RUN.json`` (every input, ω's, Γ, mesh, versions,
wall time, Newton statistics, read-outs), each written atomically. Long runs write a
checkpoint every ``checkpoint_interval_us`` and ``resume=True`` continues from it,
reproducing the uninterrupted trace.

Pump frequency: Γ = 2ω1 by default, or — ``frequency_correction`` — twice the
integrator's own discrete frequency of ω1 (its period elongation would otherwise
detune the pumped mode from Γ/2); see docs/transient.md for the step study.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import platform
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from meshes import load_mesh
from meshes.io import atomic_write

from .eigen import eigen_study
from .integrators import (NewtonStats, State, StepFailure, discrete_frequency,
                          inertia_correction, make_integrator)
from .integrators.prewarp import LowRankUpdated
from .linsolve import Factorized
from .material import Material, Prestress
from .operators import plate_operators
from .probes import hermite, phase_steps, steady_amplitudes
from .vonkarman import Modulation, VonKarmanPlate

NM_PER_UM = 1e3
BLOW_UP_UM = 1.0


@dataclass(frozen=True)
class SimulationConfig:
    """Every input of a transient run (units in the names; JSON/TOML round-trip)."""

    mesh: str = "paper"
    delta_prime: float = 0.1
    duration_us: float = 30.0
    q_factor: float = 100.0
    stiffness_damping_us: float = 0.0
    prestress_model: str = "equilibrated"
    method: str = "generalized-alpha"
    rho_inf: float = 0.9
    newmark_beta: float = 0.25
    newmark_gamma: float = 0.5
    steps_per_period: int = 100
    frequency_correction: bool = True
    prewarp_modes: int = 40
    gamma_rad_per_us: float | None = None
    initial: str = "mode1"
    initial_amplitude_nm: float = 0.005
    initial_rotation_deg: float = 0.0
    initial_run: str | None = None
    output_interval_us: float = 0.01
    checkpoint_interval_us: float = 2.0
    snapshot_interval_us: float = 0.0
    newton_tol: float = 1e-6
    nonlinear: bool = True
    sigma0_pa: float = 1e7
    material: dict = field(default_factory=lambda: Material().to_dict())

    def __post_init__(self):
        checks = [(self.duration_us > 0, "duration_us must be positive"),
                  (self.delta_prime >= 0, "delta_prime must be non-negative"),
                  (self.q_factor > 0, "q_factor must be positive"),
                  (self.steps_per_period >= 4, "steps_per_period must be at least 4"),
                  (self.prewarp_modes >= 0, "prewarp_modes must be ≥ 0 (0: off)"),
                  (self.output_interval_us > 0, "output_interval_us must be positive"),
                  (self.snapshot_interval_us >= 0, "snapshot_interval_us must be ≥ 0 (0: none)"),
                  (self.initial_amplitude_nm > 0, "initial_amplitude_nm must be positive"),
                  (self.prestress_model in ("equilibrated", "prescribed"),
                   "prestress_model must be equilibrated or prescribed"),
                  (self.method in ("newmark", "generalized-alpha"),
                   "method must be newmark or generalized-alpha"),
                  (0 <= self.rho_inf <= 1, "rho_inf must lie in [0, 1]")]
        for ok, msg in checks:
            if not ok:
                raise ValueError(msg)
        if self.gamma_rad_per_us is not None and not self.gamma_rad_per_us > 0:
            raise ValueError("gamma_rad_per_us must be positive")

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "SimulationConfig":
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = set(d) - names
        if unknown:
            raise ValueError(f"unknown configuration keys: {', '.join(sorted(unknown))}")
        return cls(**d)

    def key(self) -> str:
        """Hash of the inputs that determine the trace (checkpoint compatibility)."""
        d = self.to_dict()
        d.pop("checkpoint_interval_us")
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]


@dataclass
class RunResult:
    time_us: np.ndarray
    w_nm: np.ndarray
    meta: dict
    final_state: State | None = None

    @property
    def summary(self) -> dict:
        return self.meta["results"]


def _material(cfg: SimulationConfig) -> Material:
    return Material(**cfg.material)


def free_coordinates(clamp, fields: np.ndarray) -> np.ndarray:
    """y with T y = w for fields w (columns) in the clamped space (T has full column rank)."""
    from scipy.sparse.linalg import factorized
    solve = factorized((clamp.T @ clamp).tocsc())
    fields = np.asarray(fields)
    cols = fields.reshape(fields.shape[0], -1)
    out = np.column_stack([solve(clamp.T @ cols[:, i]) for i in range(cols.shape[1])])
    return out.reshape((clamp.shape[1],) + fields.shape[1:])


class _Prewarped:
    """The plate as the integrators see it, with the prewarped inertia."""

    def __init__(self, plate, correction):
        self._plate, self.inertia_correction = plate, correction

    def __getattr__(self, name):
        return getattr(self._plate, name)


class Simulation:
    """A prepared run: operators, modes, plate model, integrator, initial state."""

    def __init__(self, cfg: SimulationConfig, modes=None, operators=None):
        self.cfg = cfg
        self.trimesh = operators.trimesh if operators is not None else load_mesh(cfg.mesh)
        self.ops = operators or plate_operators(self.trimesh)
        material = _material(cfg)
        prestress = Prestress(cfg.sigma0_pa)
        n_modes = max(6, cfg.prewarp_modes + 1)   # one more: do not cut a degenerate pair
        if modes is None or modes.modes.shape[1] < n_modes:
            modes = eigen_study(self.trimesh, n=n_modes, material=material,
                                prestress=prestress, operators=self.ops)
        self.modes = modes
        w = self.modes.omega_rad_per_us
        self.omega0, self.omega1 = float(w[0]), float(w[1])
        self.dt = 2 * np.pi / self.omega1 / cfg.steps_per_period
        self.integrator = make_integrator(cfg.method, cfg.rho_inf, cfg.newmark_beta,
                                          cfg.newmark_gamma)
        if cfg.gamma_rad_per_us is not None:
            self.gamma = float(cfg.gamma_rad_per_us)
        elif cfg.prewarp_modes:      # the scheme rings ω1 exactly
            self.gamma = 2 * self.omega1
        elif cfg.frequency_correction:
            self.gamma = 2 * discrete_frequency(self.integrator, self.omega1, self.dt)
        else:
            self.gamma = 2 * self.omega1
        self.previous = _run_end(cfg.initial_run, self.trimesh.key) if cfg.initial_run else None
        # a continuation starts at the previous end time t0 with the pump phase it reached there
        self.t0 = 0.0 if self.previous is None else self.previous["t_us"]
        phase = 0.0 if self.previous is None else \
            self.previous["pump_phase_rad"] - self.gamma * self.t0
        self.plate = VonKarmanPlate(self.ops, material, prestress,
                                    Modulation(cfg.delta_prime, self.gamma, phase),
                                    damping_mass=self.omega1 / cfg.q_factor,
                                    damping_stiffness=cfg.stiffness_damping_us,
                                    prestress_model=cfg.prestress_model, nonlinear=cfg.nonlinear)
        self.correction, self.problem = None, self.plate
        if cfg.prewarp_modes:
            self.correction = self._prewarp(cfg.prewarp_modes)
            self.problem = _Prewarped(self.plate, self.correction)

    def _prewarp(self, n: int):
        """Inertia correction of the lowest ``n`` modes (of k_lin0, the operator the
        integrator steps), extended to the end of a degenerate pair."""
        w = self.modes.omega_rad_per_us
        while n < len(w) and abs(w[n] - w[n - 1]) < 1e-6 * w[n]:
            n += 1
        p = self.plate
        phi = self.free_modes(n)
        lam, rot = np.linalg.eigh(phi.T @ (p.k_lin0 @ phi))
        return inertia_correction(p.mass, phi @ rot, np.sqrt(lam), self.integrator, self.dt)

    def free_modes(self, n: int, modes=None) -> np.ndarray:
        """The lowest ``n`` of ``modes`` (default: this run's) in free coordinates,
        re-orthonormalised against the plate's M there (an exactly M-orthonormal basis)."""
        modes = self.modes if modes is None else modes
        phi = free_coordinates(self.ops.clamp, modes.modes[:, :n])
        return phi @ np.linalg.inv(np.linalg.cholesky(phi.T @ (self.plate.mass @ phi))).T

    def solve_mass(self):
        """A solver of the inertia the integrator steps (M, or the prewarped M')."""
        solve = Factorized(self.plate.mass).solve
        if self.correction is None:
            return solve
        return LowRankUpdated(solve, self.correction.basis, self.correction.c)

    # --- initial conditions --------------------------------------------------
    def initial_field(self):
        """(w, ẇ) on the full dofs for ``cfg.initial``, peak |w| = initial_amplitude_nm."""
        cfg, m = self.cfg, self.modes
        name = cfg.initial
        if name in ("ccw", "cw"):
            psi = m.chiral_modes[name]
            rot = np.exp(1j * np.deg2rad(cfg.initial_rotation_deg))
            w, v = (psi * rot).real, (-self.omega1 * (psi * rot).imag)  # Re(ψ e^{iωt}) at t = 0
        elif name.startswith("mode") and name[4:].isdigit():
            i = int(name[4:])
            if i >= m.modes.shape[1]:
                raise ValueError(f"initial '{name}': only modes 0–{m.modes.shape[1] - 1} computed")
            w = m.modes[:, i].copy()
            if i in (1, 2) and cfg.initial_rotation_deg:
                a = np.deg2rad(cfg.initial_rotation_deg)
                other = m.modes[:, 3 - i]
                w = np.cos(a) * w + np.sin(a) * other
            v = np.zeros_like(w)
        else:
            raise ValueError(f"unknown initial condition '{name}' (mode0…mode5, ccw, cw, or a "
                             "previous RUN.npz)")
        peak = np.abs(m.vertex_values(w)).max()
        s = cfg.initial_amplitude_nm / NM_PER_UM / peak
        return w * s, v * s

    def initial_acceleration(self, y0, v0, solve_mass):
        """a0 for a start built from eigenmodes of frequency ω: −ω² y0 plus M⁻¹ of the rest;
        for a continuation the previous run's own a (None where it kept none).

        M⁻¹K y0 would turn the eigensolver's tiny residual into large accelerations of
        the stiffest mesh modes (amplified by (ω_max/ω)²), which the undamped
        trapezoidal rule then carries along; −ω² y0 is exact for the eigen part.
        """
        if self.previous is not None:
            return self.previous["a"]
        if self.cfg.initial not in ("ccw", "cw") and not self.cfg.initial.startswith("mode"):
            return None
        i = 1 if self.cfg.initial in ("ccw", "cw") else int(self.cfg.initial[4:])
        lam = self.modes.omega_rad_per_us[i] ** 2
        if self.correction is not None and i < len(self.correction.c):
            lam /= 1 - self.correction.c[i]       # φ_i's inertia is (1 − c_i) M φ_i
        p = self.plate
        rest = p.force(y0, 0.0) - p.k_static @ y0 + p.damping @ v0
        return -lam * y0 - solve_mass(rest)

    def initial_state(self):
        """Free-coordinate (y, ẏ) at t0: a mode, a chiral mode, or a previous run's end."""
        if self.previous is not None:
            return self.previous["y"].copy(), self.previous["v"].copy()
        w, v = self.initial_field()
        # the modes lie in the clamped space: recover free coordinates by least squares on T
        y, yv = free_coordinates(self.ops.clamp, np.column_stack([w, v])).T
        return y.copy(), yv.copy()


def _run_end(path: str, mesh_key: str) -> dict:
    """The end state of a previous run's RUN.npz: time, free-coordinate y, ẏ (and the
    integrator's a where it kept one), and the pump phase it reached."""
    try:
        d = np.load(path)
    except (OSError, ValueError):
        raise ValueError(f"initial run '{path}': not a readable RUN.npz") from None
    with d:
        missing = {"final_y", "final_v", "final_t_us", "final_pump_phase_rad", "mesh_key"} - set(d)
        if missing:
            raise ValueError(f"initial run '{path}' lacks {', '.join(sorted(missing))} "
                             "(not a run file of this version)")
        if str(d["mesh_key"]) != mesh_key:
            raise ValueError(f"initial run '{path}' was run on another mesh")
        return {"t_us": float(d["final_t_us"]), "y": d["final_y"].copy(),
                "v": d["final_v"].copy(), "a": d["final_a"].copy() if "final_a" in d else None,
                "pump_phase_rad": float(d["final_pump_phase_rad"])}


def _versions() -> dict:
    import scipy
    import skfem

    from importlib.metadata import PackageNotFoundError, version
    try:
        own = version("chiral-plates")
    except PackageNotFoundError:
        own = "source"
    return {"chiral-plates": own, "numpy": np.__version__, "scipy": scipy.__version__,
            "scikit-fem": skfem.__version__, "python": platform.python_version()}


def sample_times(duration_us: float, interval_us: float) -> np.ndarray:
    """0, interval, 2·interval, … up to and including ``duration_us`` (µs)."""
    n = int(np.floor(duration_us / interval_us + 1e-9)) + 1
    return np.minimum(np.arange(n) * interval_us, duration_us)


def _paths(prefix) -> dict:
    p = Path(prefix)
    stem = p.with_suffix("") if p.suffix in (".npz", ".csv", ".json") else p
    return {k: Path(f"{stem}.{k}") for k in ("npz", "csv", "json")} | \
        {"ckpt": Path(f"{stem}.ckpt.npz"), "xdmf": Path(f"{stem}_fields.xdmf")}


def simulate(cfg: SimulationConfig, output: str | os.PathLike | None = None, resume: bool = False,
             progress: bool = True, sim: Simulation | None = None) -> RunResult:
    """Run the transient; write the run files under ``output`` (a path prefix) if given.

    A run continuing ``cfg.initial_run`` spans [t0, t0 + duration_us], t0 the previous
    end; with the same configuration it reproduces the uninterrupted trace.
    """
    t_wall = time.perf_counter()
    sim = sim or Simulation(cfg)
    plate, integ, dt, t0 = sim.problem, sim.integrator, sim.dt, sim.t0
    paths = _paths(output) if output else None
    n_steps = int(np.ceil(cfg.duration_us / dt - 1e-9))
    t_out = t0 + sample_times(cfg.duration_us, cfg.output_interval_us)
    w_out = np.full((3, len(t_out)), np.nan)
    probe = plate.probe
    # field snapshots: w at the mesh vertices every snapshot_interval_us (XDMF time series)
    vertex = None
    if cfg.snapshot_interval_us > 0:
        vertex = sim.ops.clamp[sim.ops.vertex_dofs].tocsr()
        t_snap = t0 + sample_times(cfg.duration_us, cfg.snapshot_interval_us)
        w_snap = np.full((len(t_snap), vertex.shape[0]), np.nan, dtype=np.float32)
    stats = NewtonStats()
    mass_solve = sim.solve_mass()

    def factorization(y, t):
        stats.factorizations += 1
        return integ.factorize(plate, y, t, dt, Factorized), (t, y.copy())

    start_step = 0
    if resume and paths and paths["ckpt"].exists():
        with np.load(paths["ckpt"]) as c:
            if str(c["config_key"]) != cfg.key():
                raise ValueError(f"checkpoint {paths['ckpt']} belongs to another configuration")
            state = State(float(c["t"]), c["x"].copy(), c["v"].copy(), c["a"].copy())
            start_step = int(c["step"])
            w_out[:] = c["w_out"]
            if vertex is not None:
                w_snap[:] = c["w_snap"]
            for k in ("steps", "iterations", "max_iterations", "factorizations"):
                setattr(stats, k, int(c[f"stats_{k}"]))
            stats.factorizations -= 1  # the rebuild below counts again
            factor, fact_at = factorization(c["fact_y"], float(c["fact_t"]))
    else:
        y0, v0 = sim.initial_state()
        state = integ.init(plate, y0, v0, t0, mass_solve,
                           sim.initial_acceleration(y0, v0, mass_solve))
        factor, fact_at = factorization(np.zeros_like(y0), t0)
        w_out[:, 0] = (probe @ state.x) * NM_PER_UM
        if vertex is not None:
            w_snap[0] = (vertex @ state.x) * NM_PER_UM

    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=round(cfg.duration_us, 6), initial=round(state.t - t0, 6), unit="µs",
                   desc=f"simulate {cfg.mesh} δ′={cfg.delta_prime}", leave=False,
                   bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} µs [{elapsed}<{remaining}]")
    next_ckpt = (np.floor(state.t / cfg.checkpoint_interval_us) + 1) * cfg.checkpoint_interval_us
    status, message = "completed", ""
    slow = 8
    try:
        for step in range(start_step, n_steps):
            try:
                new = integ.step(plate, state, dt, factor, cfg.newton_tol)
            except StepFailure:
                factor, fact_at = factorization(state.x, state.t)   # fresh tangent, one retry
                new = integ.step(plate, state, dt, factor, cfg.newton_tol)
            stats.record(new.iterations)
            if new.iterations > slow:
                factor, fact_at = factorization(new.x, new.t)
            cx0, cv0 = probe @ state.x, probe @ state.v
            cx1, cv1 = probe @ new.x, probe @ new.v
            if not (np.all(np.isfinite(cx1)) and np.abs(cx1).max() < BLOW_UP_UM):
                raise StepFailure(f"blow-up at t = {new.t:.4f} µs (|w| = {np.abs(cx1).max():.3g} µm)")
            sel = np.flatnonzero((t_out > state.t) & (t_out <= new.t + 1e-12))
            if len(sel):
                w_out[:, sel] = hermite(state.t, new.t, cx0, cv0, cx1, cv1, t_out[sel]) * NM_PER_UM
            if vertex is not None:
                sel = np.flatnonzero((t_snap > state.t) & (t_snap <= new.t + 1e-12))
                if len(sel):
                    w_snap[sel] = NM_PER_UM * hermite(
                        state.t, new.t, vertex @ state.x, vertex @ state.v, vertex @ new.x,
                        vertex @ new.v, t_snap[sel]).T
            state = new
            if bar is not None:
                bar.update(min(new.t - t0, cfg.duration_us) - bar.n)
            if paths and state.t >= next_ckpt and step + 1 < n_steps:
                _checkpoint(paths["ckpt"], cfg, state, step + 1, w_out, stats, fact_at,
                            w_snap if vertex is not None else None)
                next_ckpt += cfg.checkpoint_interval_us
    except StepFailure as exc:
        status, message = "failed", str(exc)
    finally:
        if bar is not None:
            bar.close()
    done = np.isfinite(w_out[0])
    t_rec, w_rec = t_out[done], w_out[:, done]
    meta = _metadata(cfg, sim, stats, status, message, time.perf_counter() - t_wall, t_rec, w_rec)
    result = RunResult(t_rec, w_rec, meta, state)
    if paths:
        meta["files"] = [str(paths[k]) for k in ("npz", "csv", "json")]
        if vertex is not None:
            done = np.isfinite(w_snap[:, 0])
            _write_snapshots(paths["xdmf"], sim, t_snap[done], w_snap[done])
            meta["files"].append(str(paths["xdmf"]))
        _write_outputs(paths, result, sim)
        if status == "completed" and paths["ckpt"].exists():
            paths["ckpt"].unlink()
    return result


def _write_snapshots(path: Path, sim: Simulation, t_us, w_nm):
    """XDMF time series of ``w_nm`` at the vertices (ParaView), with the ``region`` field.

    The writer puts its heavy data in an .h5 beside it (named inside the .xdmf, and
    placed in the working directory by meshio), so both are written in a temporary
    folder and moved in place, the .xdmf last.
    """
    import tempfile

    import meshio

    m, tm = sim.trimesh.mesh, sim.trimesh
    points = np.column_stack([m.p.T, np.zeros(m.p.shape[1])])
    path.parent.mkdir(parents=True, exist_ok=True)
    path = path.resolve()
    cwd = os.getcwd()
    with tempfile.TemporaryDirectory(dir=path.parent) as tmp:
        os.chdir(tmp)
        try:
            with meshio.xdmf.TimeSeriesWriter(path.name) as writer:
                writer.write_points_cells(points, [("triangle", m.t.T)])
                for i, t in enumerate(t_us):
                    writer.write_data(float(t), point_data={"w_nm": w_nm[i].astype(float)},
                                      cell_data={"region": [tm.region.astype(float)]})
        finally:
            os.chdir(cwd)
        os.replace(Path(tmp) / path.with_suffix(".h5").name, path.with_suffix(".h5"))
        os.replace(Path(tmp) / path.name, path)


def _checkpoint(path, cfg, state, step, w_out, stats, fact_at, w_snap=None):
    extra = {} if w_snap is None else {"w_snap": w_snap}
    arrays = dict(config_key=cfg.key(), t=state.t, x=state.x, v=state.v, a=state.a, step=step,
                  w_out=w_out, fact_t=fact_at[0], fact_y=fact_at[1], **extra,
                  **{f"stats_{k}": getattr(stats, k) for k in
                     ("steps", "iterations", "max_iterations", "factorizations")})

    def write(tmp):
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)
    atomic_write(path, write)


def _metadata(cfg, sim, stats, status, message, wall_s, t, w) -> dict:
    results = {"steady_amplitude_nm": None, "steady_amplitude_sampled_nm": None,
               "phase_steps_rad": None}
    if len(t) > 20 and status == "completed":
        amp = steady_amplitudes(t, w, refine=True)
        if all(a is not None for a in amp):
            results["steady_amplitude_nm"] = amp
            results["steady_amplitude_sampled_nm"] = steady_amplitudes(
                t, w, refine=False, settled=[True] * len(amp))
            results["phase_steps_rad"] = phase_steps(t, w, sim.gamma / 2)
    eff = sim.plate.effective_modulation()
    return {
        "config": cfg.to_dict(), "status": status, "message": message,
        "omega0_rad_per_us": sim.omega0, "omega1_rad_per_us": sim.omega1,
        "omega_rad_per_us": [float(x) for x in sim.modes.omega_rad_per_us],
        "gamma_rad_per_us": sim.gamma, "dt_us": sim.dt,
        "mesh": {"name": sim.trimesh.name, "triangles": sim.trimesh.n_triangles,
                 "dofs": sim.ops.n_dofs, "free_dofs": sim.ops.n_free, "key": sim.trimesh.key},
        "integrator": sim.integrator.describe(),
        "prewarp": None if sim.correction is None else {
            "modes": int(len(sim.correction.c)), "c_min": float(sim.correction.c.min()),
            "c_max": float(sim.correction.c.max())},
        "effective_modulation": {"own": float(eff[0, 0]), "neighbour": float(eff[1, 0]),
                                 "matrix": eff.tolist()},
        "newton": stats.to_dict(), "steps": stats.steps, "wall_s": wall_s,
        "versions": _versions(), "results": results,
        "units": {"time": "µs", "w": "nm", "omega": "rad/µs"},
    }


def _write_outputs(paths, result: RunResult, sim: Simulation):
    s = result.final_state

    def write_npz(tmp):
        with open(tmp, "wb") as fh:
            extra = {} if s.a is None else {"final_a": s.a}
            np.savez(fh, time_us=result.time_us, w_nm=result.w_nm, final_y=s.x, final_v=s.v,
                     final_t_us=s.t, final_pump_phase_rad=sim.plate.modulation.phase(s.t),
                     mesh_key=sim.trimesh.key, **extra)
    atomic_write(paths["npz"], write_npz)
    data = np.column_stack([result.time_us, result.w_nm.T])
    atomic_write(paths["csv"], lambda tmp: np.savetxt(tmp, data, delimiter=",", comments="",
                                                      header="time_us,w0_nm,w1_nm,w2_nm",
                                                      fmt="%.10g"))
    atomic_write(paths["json"], lambda tmp: Path(tmp).write_text(json.dumps(result.meta, indent=2)))
