"""The full plate's orbits by harmonic balance as an orbit family
(:class:`dynamics.orbits.OrbitFamily`): the residual of :mod:`fem.harmonic_balance` along
δ′, started from a modal orbit lifted to the mesh, read out at the region centroids as the
shooting families read theirs, Floquet multipliers on a modal basis
(:func:`fem.plate_floquet.floquet_multipliers`)."""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from dynamics.orbits import OrbitReadout, check_parameter, read_period

from .harmonic_balance import HarmonicBalance, HarmonicOrbit, solve_harmonic_balance
from .harmonic_continuation import HarmonicBranch
from .plate_floquet import floquet_multipliers
from .steady import lifted_start


@dataclass(frozen=True)
class PlateFamily:
    """The full plate's δ′ family.

    Parameters
    ----------
    balance
        The harmonic balance at the family's δ′ (:meth:`HarmonicBalance.at` for another).
    guess
        The start: harmonic-balance unknowns (:func:`fem.steady.lifted_start`).
    floquet_basis
        M-orthonormal modes (free coordinates) the Floquet multipliers are projected on.
    progress
        ``progress(iteration, relative residual, GMRES iterations)`` of each Newton step.
    """

    balance: HarmonicBalance
    guess: np.ndarray
    floquet_basis: np.ndarray
    parameter: str = "delta-prime"
    progress: object = None
    name = "fem"

    def __post_init__(self):
        if check_parameter(self.parameter) != "delta-prime":
            raise ValueError("the full plate's family varies δ′ only (one assembled "
                             "balance along it); use the modal model for "
                             f"'{self.parameter}'")

    @classmethod
    def of_modal(cls, modal_orbit, harmonics, floquet_basis=None, progress=None) -> "PlateFamily":
        """The plate that a modal model reduces, started from that model's orbit lifted to
        the mesh; Floquet on the modal basis unless ``floquet_basis`` is given."""
        model = modal_orbit.problem.model
        balance = HarmonicBalance.of_modal(model, harmonics)
        return cls(balance, lifted_start(balance, modal_orbit),
                   model.phi if floquet_basis is None else floquet_basis, progress=progress)

    @property
    def value(self) -> float:
        """δ′."""
        return self.balance.delta_prime

    def with_parameter(self, value: float) -> "PlateFamily":
        """The balance at δ′ = ``value`` (nothing reassembled; the same start)."""
        return replace(self, balance=self.balance.at(value))

    def problem(self) -> HarmonicBalance:
        """The harmonic-balance residual."""
        return self.balance

    def start(self) -> np.ndarray:
        """``guess``."""
        return self.guess

    def solve(self, start=None, max_iterations: int | None = None,
              progress=None) -> HarmonicOrbit:
        """:func:`fem.harmonic_balance.solve_harmonic_balance` (20 Newton steps at most);
        ``progress`` (default the family's own) after each Newton step."""
        bound = {} if max_iterations is None else {"max_iterations": max_iterations}
        return solve_harmonic_balance(self.balance, self.guess if start is None else start,
                                      progress=progress or self.progress, **bound)

    def orbit_of(self, u) -> HarmonicOrbit:
        """The orbit of the unknowns ``u`` (a branch point; no solver record)."""
        return HarmonicOrbit(self.balance, np.asarray(u, float), np.nan, 0, [], 0, True, 0.0)

    def unknowns(self, orbit) -> np.ndarray:
        """The harmonic-balance unknowns."""
        return orbit.x

    def readout(self, orbit, samples: int = 4096) -> OrbitReadout:
        """Centroid traces over one period from t = 0 (nm)."""
        b = orbit.problem.basis
        t = np.linspace(0.0, b.period, samples, endpoint=False)
        return read_period(t, orbit.centroid_traces_nm(t), b.omega, "nm")

    def stability(self, orbit) -> tuple:
        """(stable, multipliers) on ``floquet_basis``."""
        mu = floquet_multipliers(orbit, self.floquet_basis)
        return bool(np.abs(mu).max() < 1), mu

    def branch_problem(self, state_scale: float = 1.0,
                       parameter_scale: float = 1.0) -> HarmonicBranch:
        """:class:`fem.harmonic_continuation.HarmonicBranch` with Floquet on the family's
        basis (its own relative scales: the arguments are not used)."""
        return HarmonicBranch(self.balance, floquet_basis=self.floquet_basis)
