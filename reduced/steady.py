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

import numpy as np

from dynamics.orbits import OrbitReadout, check_parameter, read_orbit
from dynamics.periodic import OrbitProblem, solve_orbit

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
        raise ValueError("no chiral fixed point at these parameters (below threshold)")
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
    from a seeded random state of norm ~0.3. Raises ValueError where it ends chiral."""
    from .trajectory import trajectory

    tr = trajectory(params, 0.3 * np.random.default_rng(seed).standard_normal(2 * params.n),
                    t_end=t_end, window=200.0)
    if tr.end_state["state"] == "chiral":
        raise ValueError("the transient from a random start ended chiral: no non-chiral state "
                         "found to start from at these parameters")
    return tr.y[:, -1]


def steady_state(params: TrimerParams, branch: str = "chiral", guess=None) -> tuple:
    """(orbit, read-out) of the steady state on ``branch``, from ``guess`` (default: the
    averaged fixed point, for the chiral branch)."""
    problem = orbit_problem(params, branch)
    if guess is None:
        if branch != "chiral":
            raise ValueError("a non-chiral orbit needs a start (a transient's end state)")
        guess = averaged_guess(params)
    orbit = solve_orbit(problem, guess)
    return orbit, orbit_readout(orbit, params)
