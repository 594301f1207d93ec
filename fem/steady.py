"""Steady states of the modal plate model without transients (:mod:`dynamics.periodic`).

The pump satisfies σ_{j+1}(t) = σ_j(t + T/6) and w → −w is a symmetry, so a chiral
state obeys w(t + T/6) = −𝓡 w(t) with (𝓡w)(x) = w(R x), R the rotation by +120° (region
j onto region j+1); checked on a settled transient to its residual ringing (5.5e-5 on
`coarse`). On the exactly C3v-symmetric meshes 𝓡 maps the span of the modes (whole
degenerate pairs) onto itself, and its matrix in modal coordinates follows from the
vertex values: V Φ 𝓡_q = (V Φ)[π], π the vertex permutation of R.

Starts: the ccw travelling mode at a given centroid amplitude and phase against the pump
(:func:`chiral_start`, e.g. the averaged fixed point of the a-priori discrete model), or
the end state of a transient (:func:`start_from_run`).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from dynamics.orbits import OrbitReadout, ShootingFamily, check_parameter, read_orbit
from dynamics.periodic import OrbitProblem

from .eigen import CLOSED_SPAN, rotation_on_basis
from .modal import ModalModel
from .simulation import free_coordinates
from .units import NM_PER_UM


def rotation_in_modes(model: ModalModel) -> np.ndarray:
    """𝓡 in the modal coordinates of ``model`` ((𝓡w)(x) = w(R x), R = +2π/N)."""
    r_q, miss = rotation_on_basis(model.sim.ops, model.phi)
    if miss > CLOSED_SPAN:
        raise ValueError(f"the {model.n} modes do not span a rotation-invariant space "
                         f"(misfit {miss:.1e}): do not cut a degenerate pair")
    return r_q


def orbit_problem(model: ModalModel, branch: str = "chiral", symmetry=None) -> OrbitProblem:
    """The shooting problem of the ``chiral`` (over T/2N) or ``non-chiral`` orbit."""
    period = 2 * 2 * np.pi / model.gamma
    if branch == "chiral":
        s = -(rotation_in_modes(model) if symmetry is None else symmetry)
        return OrbitProblem(model, period, s, 2 * model.sim.trimesh.n_regions)
    if branch == "non-chiral":
        return OrbitProblem(model, period)
    raise ValueError(f"branch must be chiral or non-chiral, not '{branch}'")


def chiral_start(model: ModalModel, amplitude_nm: float, phase_rad: float) -> np.ndarray:
    """(q, q̇) at t = 0 of the ccw mode whose centroid j moves as
    amplitude cos(Γt/2 + φ/2 + c − 2πj/N), c = ``phase_rad`` measured against the pump
    (the discrete model's c of eq:ansatz; φ the pump's phase offset at t = 0)."""
    sim = model.sim
    psi = sim.modes.chiral_modes["ccw"]
    a = (sim.ops.centroid_probe @ psi)[0]
    z = amplitude_nm / NM_PER_UM / abs(a) * np.exp(
        1j * (0.5 * model.pump_phase(0.0) + phase_rad - np.angle(a)))
    w = psi * z
    y, v = free_coordinates(sim.ops.clamp, np.column_stack([w.real, (1j * model.gamma / 2 * w).real])).T
    q, qv = model.project(y, v)
    return np.concatenate([q, qv])


def start_from_run(model: ModalModel, end) -> np.ndarray:
    """(q, q̇) of a run's end state (``RunResult.final_state``), for a run that ended at a
    whole number of pump periods from t = 0 (so the orbit's phase is that of t = 0)."""
    q, qv = model.project(end.x, end.v)
    return np.concatenate([q, qv])


def orbit_readout(orbit, model: ModalModel, samples: int = 4096) -> OrbitReadout:
    """Centroid amplitudes (true maxima over the period, nm) and phase steps of an orbit."""
    return read_orbit(orbit, lambda z: (model.probe @ z[: model.n]) * NM_PER_UM,
                      model.gamma / 2, "nm", samples)


@dataclass(frozen=True)
class ModalFamily(ShootingFamily):
    """The modal model's orbits on ``branch`` along ``parameter``
    (:class:`dynamics.orbits.OrbitFamily`), shot from ``guess`` (:func:`chiral_start`,
    :func:`start_from_run`, or the a-priori start of ``reduction.starts.modal_family``)
    with the orbit's phase at ``t0``. The rotation 𝓡 of a chiral family is computed
    once (:func:`rotation_in_modes`) and kept along the parameter."""

    model: ModalModel
    guess: np.ndarray
    parameter: str = "delta-prime"
    branch: str = "chiral"
    t0: float = 0.0
    symmetry: np.ndarray | None = None
    name = "modal"

    def __post_init__(self):
        check_parameter(self.parameter)
        if self.branch == "chiral" and self.symmetry is None:
            object.__setattr__(self, "symmetry", rotation_in_modes(self.model))

    @property
    def value(self) -> float:
        """The parameter's current value."""
        return parameter_value(self.model, self.parameter)

    def with_parameter(self, value: float) -> "ModalFamily":
        """The model with the parameter set to ``value`` (the same start and 𝓡)."""
        return replace(self, model=with_parameter(self.model, self.parameter, value))

    def problem(self) -> OrbitProblem:
        """:func:`orbit_problem` from ``t0``."""
        problem = orbit_problem(self.model, self.branch, self.symmetry)
        return problem if self.t0 == 0 else replace(problem, t0=self.t0)

    def start(self) -> np.ndarray:
        """``guess``."""
        return self.guess

    def readout(self, orbit) -> OrbitReadout:
        """:func:`orbit_readout` (with the orbit's own model)."""
        return orbit_readout(orbit, orbit.problem.model)


def steady_state(model: ModalModel, branch: str = "chiral", guess=None, symmetry=None) -> tuple:
    """(orbit, read-out) of the modal model's steady state on ``branch`` from ``guess``."""
    if guess is None:
        raise ValueError("give a start: chiral_start(…) or start_from_run(…)")
    family = ModalFamily(model, guess, branch=branch, symmetry=symmetry)
    orbit = family.solve()
    return orbit, family.readout(orbit)


def with_parameter(model: ModalModel, name: str, value: float) -> ModalModel:
    """``model`` with δ′ (``delta-prime``), Γ/2ω1 (``detuning``) or Q (``q-factor``) set."""
    w1 = model.sim.omega1
    if check_parameter(name) == "delta-prime":
        return model.with_pump(delta_prime=value)
    if name == "detuning":
        return model.with_pump(gamma_rad_per_us=2 * w1 * value)
    return model.with_pump(damping_mass=w1 / value)              # q-factor


def parameter_value(model: ModalModel, name: str) -> float:
    """The current value of the continuation parameter ``name``."""
    w1 = model.sim.omega1
    return {"delta-prime": model.delta_prime, "detuning": model.gamma / (2 * w1),
            "q-factor": w1 / model.rayleigh.mass_per_us}[name]


def lifted_start(problem, orbit) -> np.ndarray:
    """The harmonic-balance unknowns of a modal orbit lifted to the mesh (y = Φq), fitted
    on 8 samples per kept harmonic over the orbit's period."""
    model = orbit.problem.model
    n = 8 * max(problem.basis.harmonics) + 8
    t = orbit.problem.t0 + np.arange(n) * (orbit.problem.period / n)
    return problem.from_samples(t, model.phi @ orbit.sample(t)[: model.n])
