"""Every input of a plate run, as one serialisable value (units in the names).

:class:`SimulationConfig` is what ``chiral-plates simulate`` builds from its flags and
``--config`` TOML (the same keys), what RUN.json records, and what a checkpoint is keyed
by. Its field defaults are the only defaults: the command line leaves unset flags out.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import asdict, dataclass, field

from dynamics.integrators import DEFAULT_RHO_INF, INTEGRATORS
from runfiles import config_from_dict

from .damping import RayleighDamping
from .material import Material, material_preset

PRESTRESS_MODELS = ("equilibrated", "prescribed")
PLATE_FIELDS = ("mesh", "material", "sigma0_pa", "prestress_model", "nonlinear", "q_factor",
                "stiffness_damping_us")
"""The fields that describe the plate itself (geometry, material, prestress, damping),
apart from how a run pumps, starts and steps it: what every a-priori quantity of a run's
plate and every cache of them is keyed by."""
PUMP_FORMS = ("gamma_rad_per_us", "detuning")
"""The two forms of the pump frequency: Γ itself, or Γ/2ω1."""


def over_pump(fields: dict, pump: dict) -> dict:
    """``fields`` with the pump of ``pump`` (either form, or both) in place of theirs: a
    pump given in one form drops the other form of the one it overrides (a flag over a
    device, a sweep case over its device). A ``pump`` without one changes nothing."""
    given = {k: pump[k] for k in PUMP_FORMS if pump.get(k) is not None}
    if not given:
        return dict(fields)
    return {**{k: v for k, v in fields.items() if k not in PUMP_FORMS}, **given}


MAX_TRACE_SAMPLES = 2_000_000     # 3 traces × 2e6 samples: 48 MB in RUN.npz, 110 MB of CSV
MAX_SNAPSHOTS = 20_000


@dataclass(frozen=True)
class SimulationConfig:
    """Every input of a transient run (units in the names; JSON/TOML round-trip).

    Parameters
    ----------
    mesh
        Preset name (``coarse``, ``paper``, ``fine``) or a mesh file.
    delta_prime
        Modulation strength δ′ of eq:stressmod.
    duration_us
        Simulated time (µs).
    q_factor
        Q at ω1: Rayleigh mass damping α_dM = ω1/Q.
    stiffness_damping_us
        Rayleigh stiffness damping β_dK (µs).
    prestress_model
        ``equilibrated`` (initial stress, redistributed in-plane) or ``prescribed``.
    method, rho_inf, newmark_beta, newmark_gamma
        Time integrator (a key of :data:`dynamics.integrators.INTEGRATORS`) and its settings.
    steps_per_period
        Time steps per period 2π/ω1.
    frequency_correction
        Without prewarping: pump at twice the integrator's discrete ω1.
    prewarp_modes
        Number of lowest modes rung at their exact frequency (0: off).
    gamma_rad_per_us
        Pump frequency Γ (default 2ω1, or the corrected value).
    detuning
        Γ as a multiple of that default, Γ/2ω1 (instead of ``gamma_rad_per_us``; None:
        1). Out of the checkpoint key while None, so keys made before it stay valid.
    initial, initial_amplitude_nm, initial_rotation_deg
        Start shape (``mode0``…, ``ccw``, ``cw``), its peak |w| (nm) and rotation within
        the degenerate pair.
    initial_run
        A previous run to continue (its end time, state and pump phase).
    output_interval_us, checkpoint_interval_us, snapshot_interval_us
        Trace sampling, checkpoint spacing and field-snapshot spacing (0: none), µs.
    newton_tol
        Relative Newton tolerance per step.
    nonlinear
        False drops the geometric (von Kármán) nonlinearity.
    sigma0_pa
        Base prestress σ0 (Pa).
    material
        :class:`fem.material.Material` fields, or the name of a preset of
        :data:`fem.material.MATERIALS` (stored as its fields).
    drives
        Harmonic forces ``REGION:FORCE_nN:OMEGA_rad_per_us`` (:class:`dynamics.drive.Drive`),
        a point force at the region's centroid each (modal model).
    temperature_k, seed
        Thermomechanical force noise at this temperature (K, 0: none), consistent with the
        damping (:mod:`dynamics.langevin`), from this seed (modal model).
    device
        The device file the run was described by (``--device``, :mod:`fem.device`),
        recorded whole; the fields above are what the run uses.
    """

    mesh: str = "paper"
    delta_prime: float = 0.1
    duration_us: float = 30.0
    q_factor: float = 100.0
    stiffness_damping_us: float = 0.0
    prestress_model: str = "equilibrated"
    method: str = "generalized-alpha"
    rho_inf: float = DEFAULT_RHO_INF
    newmark_beta: float = 0.25
    newmark_gamma: float = 0.5
    steps_per_period: int = 100
    frequency_correction: bool = True
    prewarp_modes: int = 40
    gamma_rad_per_us: float | None = None
    detuning: float | None = None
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
    material: dict | str = field(default_factory=lambda: Material().to_dict())
    drives: list = field(default_factory=list)
    temperature_k: float = 0.0
    seed: int = 0
    device: dict | None = None

    def __post_init__(self):
        if isinstance(self.material, str):      # a preset, recorded by its values
            object.__setattr__(self, "material", material_preset(self.material).to_dict())
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, float) and not math.isfinite(v):
                raise ValueError(f"{f.name} must be finite, got {v}")
        for ok, msg in self._checks():
            if not ok:
                raise ValueError(msg)
        self.material_object()                  # the material's own checks
        self.drive_list()                       # each drive's own checks

    def _checks(self):
        samples = self.duration_us / self.output_interval_us if self.output_interval_us > 0 else 0
        frames = self.duration_us / self.snapshot_interval_us if self.snapshot_interval_us > 0 else 0
        return [
            (bool(self.mesh.strip()), "mesh must be a preset name or a mesh file"),
            (self.duration_us > 0, "duration_us must be positive"),
            (0 <= self.delta_prime < 1, f"delta_prime must lie in [0, 1), got {self.delta_prime}: "
             "at δ′ ≥ 1 the prestress of a region reaches zero or goes negative"),
            (self.q_factor > 0, "q_factor must be positive"),
            (self.stiffness_damping_us >= 0, "stiffness_damping_us must be ≥ 0"),
            (4 <= self.steps_per_period <= 100_000, "steps_per_period must lie in [4, 100000]"),
            (0 <= self.prewarp_modes <= 500, "prewarp_modes must lie in [0, 500] (0: off)"),
            (self.gamma_rad_per_us is None or self.gamma_rad_per_us > 0,
             "gamma_rad_per_us must be positive"),
            (self.detuning is None or 0 < self.detuning < 2,
             f"detuning Γ/2ω1 must lie in (0, 2), got {self.detuning}"),
            (self.detuning is None or self.gamma_rad_per_us is None,
             "give the pump as gamma_rad_per_us or as detuning, not both"),
            (self.initial in ("ccw", "cw") or (self.initial.startswith("mode")
                                               and self.initial[4:].isdigit())
             or (self.initial.startswith("random") and self.initial[6:].isdigit()),
             f"unknown initial condition '{self.initial}' (mode0, mode1, …, ccw, cw or "
             "random0, random1, … (a seeded random field); a previous run goes to initial_run)"),
            (0 < self.initial_amplitude_nm < 1000, "initial_amplitude_nm must lie in (0, 1000) nm"),
            (0 < self.output_interval_us <= self.duration_us,
             "output_interval_us must be positive and at most duration_us"),
            (samples <= MAX_TRACE_SAMPLES, f"duration_us / output_interval_us = {samples:.3g} "
             f"samples exceeds {MAX_TRACE_SAMPLES:.0e}: choose a larger output_interval_us"),
            (self.checkpoint_interval_us > 0, "checkpoint_interval_us must be positive"),
            (self.snapshot_interval_us == 0 or 0 < self.snapshot_interval_us <= self.duration_us,
             "snapshot_interval_us must be 0 (none) or positive and at most duration_us"),
            (frames <= MAX_SNAPSHOTS, f"{frames:.3g} field snapshots exceed {MAX_SNAPSHOTS}: "
             "choose a larger snapshot_interval_us"),
            (0 < self.newton_tol <= 1e-2, "newton_tol must lie in (0, 0.01]"),
            (self.sigma0_pa > 0, "sigma0_pa must be positive"),
            (self.prestress_model in PRESTRESS_MODELS,
             f"prestress_model must be {' or '.join(PRESTRESS_MODELS)}"),
            (self.method in INTEGRATORS, f"method must be {' or '.join(INTEGRATORS)}"),
            (0 <= self.rho_inf <= 1, "rho_inf must lie in [0, 1]"),
            (self.temperature_k >= 0, "temperature_k must be ≥ 0"),
            (self.method != "newmark" or (0 < self.newmark_beta <= 0.5
                                          and 0 <= self.newmark_gamma <= 1),
             "Newmark needs 0 < newmark_beta ≤ 0.5 and 0 ≤ newmark_gamma ≤ 1"),
        ]

    def material_object(self) -> Material:
        """The :class:`Material` of ``material``."""
        return config_from_dict(Material, dict(self.material), "material")

    def drive_list(self) -> tuple:
        """The :class:`dynamics.drive.Drive` of each entry of ``drives``."""
        from dynamics.drive import Drive

        return tuple(Drive.parse(d) for d in self.drives)

    def to_dict(self) -> dict:
        """Every field, JSON-ready."""
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict, where: str = "configuration") -> "SimulationConfig":
        """From a dict of field values (TOML, JSON), every type checked."""
        return config_from_dict(cls, d, where)

    def replace(self, **changes) -> "SimulationConfig":
        """A copy with ``changes``."""
        return dataclasses.replace(self, **changes)

    def damping(self, omega1_rad_per_us: float) -> RayleighDamping:
        """The plate's damping (:mod:`fem.damping`): α_dM = ω1/Q, β_dK as given."""
        return RayleighDamping.from_q(self.q_factor, omega1_rad_per_us, self.stiffness_damping_us)

    def key(self) -> str:
        """Hash of the inputs that determine the trace (checkpoint compatibility)."""
        d = self.to_dict()
        d.pop("checkpoint_interval_us")
        d.pop("device")           # a record: the fields it set are in d
        # later fields: the keys of runs without them stay
        for name, unset in (("detuning", None), ("drives", []), ("temperature_k", 0.0),
                            ("seed", 0)):
            if d[name] == unset:
                d.pop(name)
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]
