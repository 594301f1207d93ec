"""What every orbit family shares: the names of its continuation parameters and the
typed read-out of a steady orbit at the resonators (the trimer's x_j, a plate's region
centroids), whatever model made it."""
from __future__ import annotations

from dataclasses import dataclass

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
    """

    amplitude: tuple[float, ...]
    phase_steps_rad: tuple[float, ...]
    length_unit: str

    @property
    def amplitude_nm(self) -> tuple[float, ...]:
        """The amplitudes of a plate (ValueError for a dimensionless model)."""
        if self.length_unit != "nm":
            raise ValueError(f"amplitudes are in units of {self.length_unit}, not nm")
        return self.amplitude

    def to_dict(self) -> dict:
        """The ``steady`` JSON's read-out: ``amplitude_nm`` (a plate) or ``amplitude``."""
        key = "amplitude_nm" if self.length_unit == "nm" else "amplitude"
        return {key: list(self.amplitude), "phase_steps_rad": list(self.phase_steps_rad)}


def read_orbit(orbit, positions, omega: float, length_unit: str,
               samples: int = 4096) -> OrbitReadout:
    """:class:`OrbitReadout` of a :class:`~dynamics.periodic.PeriodicOrbit`: one period
    sampled at ``samples`` points, ``positions(states)`` the resonators' displacements
    (rows) of the sampled states (columns), ``omega`` the response frequency Γ/2."""
    # here, not at the top: the command line reads PARAMETERS at start-up, and the
    # read-outs bring scipy.signal (0.4 s)
    from .readouts import periodic_maxima, phase_steps

    p = orbit.problem
    t = p.t0 + np.linspace(0.0, p.period, samples, endpoint=False)
    w = positions(orbit.sample(t))
    return OrbitReadout(tuple(periodic_maxima(w)), tuple(phase_steps(t, w, omega, 1.0)),
                        length_unit)
