"""What every orbit family shares: the names of its continuation parameters, the typed
read-out of a steady orbit at the resonators (the trimer's x_j, a plate's region
centroids), and the one orbit-family interface (:class:`OrbitFamily`) that the trimer
(any N, ``reduced.steady.TrimerFamily``), the extended model
(``reduced.extended.ExtendedFamily``), the modal model (``fem.steady.ModalFamily``) and
the full plate by harmonic balance (``fem.plate_family.PlateFamily``) implement, and
that ``steady``, ``continuation`` and the tongue are written against."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

PARAMETERS = ("delta-prime", "detuning", "q-factor")
"""The continuation parameters of every orbit family: δ′ (the discrete model's δ),
the detuning Γ/2ω1 (γ/2ω) and the quality factor Q of the pumped mode."""


def check_parameter(name: str) -> str:
    """``name`` if it is one of :data:`PARAMETERS`, else a ValueError naming them."""
    if name not in PARAMETERS:
        raise ValueError(f"unknown parameter '{name}' (one of {', '.join(PARAMETERS)})")
    return name


@dataclass(frozen=True)
class OrbitReadout:
    """A steady orbit at the resonators.

    Attributes
    ----------
    amplitude
        The true maximum of each resonator's displacement over the period, in
        ``length_unit``.
    phase_steps_rad
        arg(c_{j+1}/c_j) of the lock-in amplitudes at Γ/2 (−2π/N for the ccw state).
    length_unit
        ``nm`` (a plate's centroid displacement) or ``1`` (the discrete model's x_j).
    fundamental, third_harmonic
        |c| of each resonator's Fourier component at Γ/2 and at 3Γ/2 over one period, in
        ``length_unit`` (the 3ω content is the 1:3 internal resonance's signature,
        docs/modal.md).
    """

    amplitude: tuple[float, ...]
    phase_steps_rad: tuple[float, ...]
    length_unit: str
    fundamental: tuple[float, ...] = ()
    third_harmonic: tuple[float, ...] = ()

    def _in_nm(self, values):
        if self.length_unit != "nm":
            raise ValueError(f"amplitudes are in units of {self.length_unit}, not nm")
        return values

    @property
    def amplitude_nm(self) -> tuple[float, ...]:
        """The amplitudes of a plate (ValueError for a dimensionless model)."""
        return self._in_nm(self.amplitude)

    @property
    def fundamental_nm(self) -> tuple[float, ...]:
        """The Γ/2 Fourier amplitudes of a plate (ValueError for a dimensionless model)."""
        return self._in_nm(self.fundamental)

    @property
    def third_harmonic_nm(self) -> tuple[float, ...]:
        """The 3Γ/2 Fourier amplitudes of a plate (ValueError for a dimensionless model)."""
        return self._in_nm(self.third_harmonic)

    def to_dict(self) -> dict:
        """The ``steady`` JSON's read-out: ``amplitude_nm``, ``fundamental_nm``,
        ``third_harmonic_nm`` (a plate; no suffix for a dimensionless model) and
        ``phase_steps_rad``."""
        suffix = "_nm" if self.length_unit == "nm" else ""
        return {f"amplitude{suffix}": list(self.amplitude),
                "phase_steps_rad": list(self.phase_steps_rad),
                f"fundamental{suffix}": list(self.fundamental),
                f"third_harmonic{suffix}": list(self.third_harmonic)}


def read_period(t, w, omega: float, length_unit: str) -> OrbitReadout:
    """:class:`OrbitReadout` of one period of displacements ``w`` (resonators as rows)
    sampled evenly at ``t`` (the period once, end excluded), ``omega`` the response
    frequency Γ/2."""
    # here, not at the top: the command line reads PARAMETERS at start-up, and the
    # read-outs bring scipy.signal (0.4 s)
    from .readouts import periodic_maxima, phase_steps

    w = np.atleast_2d(w)
    turns = np.exp(-1j * omega * (np.asarray(t) - t[0]))
    fourier = [tuple(float(a) for a in 2 * np.abs((w * turns ** k).mean(axis=1)))
               for k in (1, 3)]
    return OrbitReadout(tuple(periodic_maxima(w)), tuple(phase_steps(t, w, omega, 1.0)),
                        length_unit, *fourier)


def read_orbit(orbit, positions, omega: float, length_unit: str,
               samples: int = 4096) -> OrbitReadout:
    """:class:`OrbitReadout` of a :class:`~dynamics.periodic.PeriodicOrbit`: one period
    sampled at ``samples`` points, ``positions(states)`` the resonators' displacements
    (rows) of the sampled states (columns), ``omega`` the response frequency Γ/2."""
    p = orbit.problem
    t = p.t0 + np.linspace(0.0, p.period, samples, endpoint=False)
    return read_period(t, positions(orbit.sample(t)), omega, length_unit)


class OrbitFamily(Protocol):
    """A model's steady orbits along one continuation parameter (one of
    :data:`PARAMETERS`): what ``steady``, ``continuation`` and the tongue need of any
    model. Families are immutable: :meth:`with_parameter` returns another.

    Attributes
    ----------
    name
        The model (``trimer``, ``extended``, ``modal``, ``fem``).
    parameter
        The continuation parameter.
    """

    name: str
    parameter: str

    @property
    def value(self) -> float:
        """The parameter's value of this family member."""

    def with_parameter(self, value: float) -> "OrbitFamily":
        """The same family at another parameter value."""

    def problem(self):
        """The orbit problem at :attr:`value`: a flow to shoot
        (:class:`dynamics.periodic.OrbitProblem`) or a residual (a harmonic balance)."""

    def start(self) -> np.ndarray:
        """The unknowns to start the solver from (an averaged fixed point, a transient's
        end, a lifted modal orbit)."""

    def solve(self, start=None, max_iterations: int | None = None, progress=None):
        """The orbit from ``start`` (default :meth:`start`);
        :class:`dynamics.bounds.NotConverged` where the solver does not converge within
        its bound. ``progress(iteration, relative residual, work so far)`` after each
        Newton iteration (work: flow evaluations, or GMRES iterations of that step)."""

    def orbit_of(self, u: np.ndarray):
        """The orbit whose unknowns are ``u`` (a converged branch point), to read out."""

    def unknowns(self, orbit) -> np.ndarray:
        """The unknowns of an orbit (what :meth:`orbit_of` takes back)."""

    def readout(self, orbit) -> OrbitReadout:
        """The orbit at the resonators."""

    def stability(self, orbit) -> tuple:
        """(stable, Floquet multipliers by decreasing modulus) of an orbit."""

    def branch_problem(self, state_scale: float, parameter_scale: float):
        """The continuation's problem (:class:`dynamics.continuation.BranchProblem`) of
        this family's branch, with a ``start(u, p)`` that converges a first point."""


class NoStart(ValueError):
    """No orbit of the branch found at these parameters to start from (a transient ended
    in another state); a continuation may start it elsewhere in its range."""


class BelowThreshold(NoStart):
    """No orbit of the branch at these parameters to start from: the zero state is stable
    here (below the parametric threshold); the branch is born at the threshold
    (:func:`dynamics.orbit_branches.continuation_from_threshold`)."""


MARGINAL = 1e-8
"""Floquet multipliers within this of the unit circle are marginal: the orbit solvers'
monodromy is accurate to ~1e-10, so a verdict inside it would be round-off's."""

ZERO_STATE = 1e-6
"""A solved orbit whose state is this small against its start's is the zero state."""


class ShootingFamily:
    """What a family solved by shooting (:mod:`dynamics.periodic`) shares; a concrete
    family adds ``name``, ``parameter``, ``value``, ``with_parameter``, ``problem``,
    ``start`` and ``readout``."""

    def solve(self, start=None, max_iterations: int | None = None, progress=None):
        """:func:`dynamics.periodic.solve_orbit` from ``start`` (default :meth:`start`)."""
        from .periodic import solve_orbit

        bound = {} if max_iterations is None else {"max_iterations": max_iterations}
        start = self.start() if start is None else start
        orbit = solve_orbit(self.problem(), start, verbose=progress, **bound)
        # the zero state solves every pumped family's equations: never report it as the
        # orbit asked for (far off resonance Newton falls to it from any start)
        if np.linalg.norm(orbit.z0) <= ZERO_STATE * np.linalg.norm(start):
            raise ValueError(f"the {self.name} orbit solver converged to the zero state "
                             f"(|state| {np.linalg.norm(orbit.z0):.2g} from a start of "
                             f"{np.linalg.norm(start):.2g}): no such orbit at these parameters "
                             "(below the parametric threshold or off resonance)")
        return orbit

    def value_of(self, name: str) -> float:
        """The value of another of :data:`PARAMETERS` in this family member."""
        from dataclasses import replace

        return replace(self, parameter=check_parameter(name)).value

    def with_values(self, values: dict):
        """The family with several of :data:`PARAMETERS` set (``{name: value}``), still
        along its own parameter: a point of a two-parameter map."""
        from dataclasses import replace

        member = self
        for name, value in values.items():
            member = replace(replace(member, parameter=check_parameter(name))
                             .with_parameter(value), parameter=self.parameter)
        return member

    def orbit_of(self, u):
        """The orbit through the state ``u`` at t0 (no multipliers, no iterations)."""
        from .periodic import PeriodicOrbit

        return PeriodicOrbit(self.problem(), np.asarray(u, float), np.array([]), 0, 0.0, 0)

    def unknowns(self, orbit) -> np.ndarray:
        """The state at t0."""
        return orbit.z0

    def stability(self, orbit) -> tuple:
        """(stable, multipliers) from the shooting Jacobian."""
        return orbit.stable, orbit.multipliers

    def branch_problem(self, state_scale: float, parameter_scale: float):
        """:class:`dynamics.periodic.OrbitBranch` of the family's problems."""
        from .periodic import OrbitBranch

        return OrbitBranch(lambda p: self.with_parameter(p).problem(), state_scale,
                           parameter_scale)
