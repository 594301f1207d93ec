"""Steady states of the discrete ring without transients: periodic orbits of the full
equations (eq:trimereomwithalpha) and equilibria of the averaged chiral equation
(eq:reducedeom in the frame turning at Δγ/2), both continued in δ, detuning or Q.

The chiral orbit satisfies x_j(t + T/2N) = −x_{j+1}(t), T = 2·2π/γ: the shooting spans
T/6 for the trimer (:func:`chiral_symmetry`). Its start: the averaged fixed point
(r*, c*) of eq:trimerfp as a state (eq:ansatz). A non-chiral orbit is shot over the whole
period from a transient's end. Parameters are the paper's: ``delta-prime`` is δ,
``detuning`` is γ/2ω, ``q-factor`` is ω/ε (the quality factor of the travelling mode).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from dynamics.orbits import (BelowThreshold, NoStart, OrbitReadout, ShootingFamily, check_parameter,
                             read_orbit)
from dynamics.periodic import OrbitProblem

from .averaging import fixed_point_amplitude, fixed_point_phase
from .model import TrimerModel, TrimerParams, chiral_state

def chiral_symmetry(n: int) -> np.ndarray:
    """S with (S x)_j = −x_{j+1}: a chiral orbit obeys x(t + T/2N) = S x(t)."""
    return -np.roll(np.eye(n), 1, axis=1)


def orbit_problem(params: TrimerParams, branch: str = "chiral") -> OrbitProblem:
    """The shooting problem of the ``chiral`` (symmetry-reduced) or ``non-chiral`` orbit."""
    period = 2 * 2 * np.pi / params.gamma_value
    if branch == "chiral":
        return OrbitProblem(TrimerModel(params), period, chiral_symmetry(params.n), 2 * params.n)
    if branch == "non-chiral":
        return OrbitProblem(TrimerModel(params), period)
    raise ValueError(f"branch must be chiral or non-chiral, not '{branch}'")


def averaged_guess(params: TrimerParams) -> np.ndarray:
    """The chiral state of the averaged fixed point (r*, c*) at t = 0 (eq:ansatz)."""
    r, c = fixed_point_amplitude(params), fixed_point_phase(params)
    if not np.isfinite(r):
        raise BelowThreshold("no chiral fixed point at these parameters (below threshold)")
    return chiral_state(r, c, params)


def with_parameter(params: TrimerParams, name: str, value: float) -> TrimerParams:
    """``params`` with the continuation parameter ``name`` set to ``value``."""
    if check_parameter(name) == "delta-prime":
        return params.with_(delta=float(value))
    if name == "detuning":
        return params.with_(gamma=2 * params.omega * float(value))
    return params.with_(epsilon=params.omega / float(value))      # q-factor


def parameter_value(params: TrimerParams, name: str) -> float:
    """The current value of the continuation parameter ``name``."""
    return {"delta-prime": params.delta, "detuning": params.gamma_value / (2 * params.omega),
            "q-factor": params.omega / params.epsilon if params.epsilon else np.inf}[name]


def orbit_readout(orbit, params: TrimerParams, samples: int = 2048) -> OrbitReadout:
    """Amplitude (max of each x_j over the period, in the model's length unit) and phase
    steps of an orbit."""
    return read_orbit(orbit, lambda z: z[: params.n], params.gamma_value / 2, "1", samples)


def non_chiral_start(params: TrimerParams, seed: int = 1, t_end: float = 20000.0) -> np.ndarray:
    """A start for the non-chiral orbit: the end of a long transient (``t_end`` in 1/ω0)
    from a seeded random state of norm ~0.3. Raises :class:`~dynamics.orbits.NoStart`
    where it ends otherwise (chiral, decayed, unsettled)."""
    from .trajectory import trajectory

    tr = trajectory(params, 0.3 * np.random.default_rng(seed).standard_normal(2 * params.n),
                    t_end=t_end, window=200.0)
    if tr.end_state["state"] != "non-chiral":
        raise NoStart(f"the transient from a random start ended {tr.end_state['state']}: no "
                      "non-chiral state found to start from at these parameters")
    return tr.y[:, -1]


@dataclass(frozen=True)
class TrimerFamily(ShootingFamily):
    """The ring's orbits on ``branch`` along ``parameter`` (:class:`dynamics.orbits.OrbitFamily`).

    Parameters
    ----------
    params
        The ring (any N) at the family's parameter value.
    parameter
        One of :data:`dynamics.orbits.PARAMETERS`.
    branch
        ``chiral`` (shot over T/2N) or ``non-chiral`` (over T).
    guess
        The start; default the averaged fixed point (chiral branch only).
    """

    params: TrimerParams
    parameter: str = "delta-prime"
    branch: str = "chiral"
    guess: np.ndarray | None = None
    name = "trimer"

    def __post_init__(self):
        check_parameter(self.parameter)

    @property
    def value(self) -> float:
        """The parameter's current value."""
        return parameter_value(self.params, self.parameter)

    def with_parameter(self, value: float) -> "TrimerFamily":
        """The ring with the parameter set to ``value`` (the same start)."""
        return replace(self, params=with_parameter(self.params, self.parameter, value))

    def problem(self) -> OrbitProblem:
        """The shooting problem (:func:`orbit_problem`)."""
        return orbit_problem(self.params, self.branch)

    def start(self) -> np.ndarray:
        """``guess``, else the averaged fixed point (ValueError below threshold)."""
        if self.guess is not None:
            return self.guess
        if self.branch != "chiral":
            raise ValueError("a non-chiral orbit needs a start (a transient's end state)")
        return averaged_guess(self.params)

    def readout(self, orbit) -> OrbitReadout:
        """:func:`orbit_readout` (with the orbit's own parameters)."""
        return orbit_readout(orbit, orbit.problem.model.params)


def steady_state(params: TrimerParams, branch: str = "chiral", guess=None) -> tuple:
    """(orbit, read-out) of the steady state on ``branch``, from ``guess`` (default: the
    averaged fixed point, for the chiral branch)."""
    family = TrimerFamily(params, branch=branch, guess=guess)
    orbit = family.solve()
    return orbit, family.readout(orbit)
