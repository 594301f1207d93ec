"""Weak harmonic drives on a model: M ẍ + C ẋ + f(x, t) = Σ_d F_d cos(ω_d t) b_d.

A drive is written ``REGION:FORCE:OMEGA`` on the command line (``simulate --drive``):
the resonator it acts on, its amplitude F (nN on a plate, the model's own force unit on
the discrete ring) and its angular frequency ω (rad/µs, or in units of Ω on the ring).
What a unit drive on a resonator is as a generalised force (a point force at a plate's
region centroid, the ring's e_j) is the model's :func:`loads`; this module only adds it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Drive:
    """F cos(ω t) on one resonator.

    Attributes
    ----------
    region
        The resonator (0 … N−1: a plate's region, the ring's oscillator).
    force
        Amplitude F (nN on a plate).
    omega
        Angular frequency ω (rad/µs on a plate).
    """

    region: int
    force: float
    omega: float

    def __post_init__(self):
        if self.region < 0:
            raise ValueError(f"a drive's region must be 0 or more, got {self.region}")
        if not (np.isfinite(self.force) and np.isfinite(self.omega) and self.omega > 0):
            raise ValueError(f"a drive needs a finite force and a positive frequency, got "
                             f"{self.force} at {self.omega}")

    @classmethod
    def parse(cls, text: str) -> "Drive":
        """``REGION:FORCE:OMEGA`` (ValueError naming the form otherwise)."""
        parts = str(text).split(":")
        try:
            if len(parts) != 3:
                raise ValueError
            return cls(int(parts[0]), float(parts[1]), float(parts[2]))
        except ValueError as err:
            detail = f": {err}" if str(err) else ""
            raise ValueError(f"drive '{text}' is not REGION:FORCE:OMEGA (e.g. 0:1e-4:3.3)"
                             f"{detail}") from None

    def __str__(self) -> str:
        return f"{self.region}:{self.force!r}:{self.omega!r}"


class Driven:
    """``model`` with drives added: f(x, t) − Σ_d F_d cos(ω_d t) b_d, where b_d is the
    column ``loads[:, d.region]``; the tangent and everything else are the model's own
    (a :class:`dynamics.SecondOrderModel` wherever ``model`` is)."""

    def __init__(self, model, drives, loads: np.ndarray):
        loads = np.asarray(loads)
        for d in drives:
            if d.region >= loads.shape[1]:
                raise ValueError(f"drive on region {d.region}: the model has regions "
                                 f"0 … {loads.shape[1] - 1}")
        self.model, self.drives = model, tuple(drives)
        self._loads = np.column_stack([loads[:, d.region] * d.force for d in self.drives])
        self._omegas = np.array([d.omega for d in self.drives])

    def __getattr__(self, name):
        return getattr(self.model, name)

    def external_force(self, t: float) -> np.ndarray:
        """Σ_d F_d cos(ω_d t) b_d."""
        return self._loads @ np.cos(self._omegas * t)

    def force(self, x, t: float) -> np.ndarray:
        """The model's internal force less the drives."""
        return self.model.force(x, t) - self.external_force(t)

    def tangent(self, x, t: float):
        """The model's tangent (the drives do not depend on x)."""
        return self.model.tangent(x, t)


@dataclass(frozen=True)
class Ports:
    """How a model is driven and read at its resonators (the N centroids of a plate, the
    ring's oscillators): what a transmission S_ji is measured between.

    Attributes
    ----------
    loads
        (n, N): the generalised force of a unit force on resonator i (column i).
    readout
        (N, n): the displacement of resonator j (row j) in ``length_unit``.
    force_unit, length_unit
        ``nN`` and ``nm`` on a plate, ``1`` on the dimensionless ring.
    drive_shape
        What a unit force on a resonator is: ``centroid`` (a point force there) or
        ``region`` (uniform pressure over the region, of unit resultant).
    """

    loads: np.ndarray
    readout: np.ndarray
    force_unit: str
    length_unit: str
    drive_shape: str = "centroid"

    @property
    def count(self) -> int:
        """N, the number of resonators."""
        return self.readout.shape[0]
