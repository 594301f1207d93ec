"""The trimer extended by the plate's fully symmetric singlets near 3ω: the 1:3 internal
resonance (docs/modal.md) as a discrete model.

eq:trimereomwithalpha for x_j (lengths in R*, τ = ω0 t) plus one coordinate z_s per A1
singlet, with the resonators' mass, coupled through one energy and the pump:

    z̈ + ε_z ż + Ω_z² z + g·(4/3)Σ_j x_j³ + h·z·(2/3)Σ_j x_j² + δ′ Σ_j cos(γτ + β_j) Σ_k C_jk x_k = 0
    ẍ_j + (trimer terms) + 4g·z·x_j² + (2/3)h·z²·x_j + δ′ Σ_i cos(γτ + β_i) C_ij z = 0

g (the 3ω forcing of a chiral state r cos(ωτ − 2πj/3): g r³), h (its tuning
Ω_z,eff² = Ω_z² + h r²) and C (own on the diagonal, neighbour off it, per unit δ′) are
the a-priori values of ``chiral-plates modal-parameters`` (key ``internal_resonance``),
rescaled to lengths in R*. The centroid a trace measures is x_j + w_z z. With g = h = 0
and C = 0 every x trajectory and fixed point is the trimer's (tests/reduced).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from dynamics.orbits import OrbitReadout, ShootingFamily, check_parameter, read_orbit
from dynamics.periodic import OrbitProblem

from .model import TrimerModel, TrimerParams
from .steady import averaged_guess, chiral_symmetry, parameter_value


@dataclass(frozen=True)
class Singlet:
    """One fully symmetric coordinate z (units of the model: lengths in R*, time 1/ω0)."""

    omega_ratio: float            # Ω_z/ω0
    epsilon: float                # its damping
    forcing: float = 0.0          # g
    tuning: float = 0.0           # h
    centroid_weight: float = 0.0  # w_z: centroid displacement per unit z
    pump_own: float = 0.0         # C_jj per unit δ′
    pump_neighbour: float = 0.0   # C_jk, k ≠ j, per unit δ′

    @classmethod
    def from_apriori(cls, entry: dict, r_star_nm: float) -> "Singlet":
        """From an ``internal_resonance`` entry (lengths in centroid nm) for lengths in R*."""
        s = r_star_nm ** 2          # cubic-force coefficients scale with length²
        return cls(entry["omega_ratio"], entry["epsilon"], entry["forcing"] * s,
                   entry["tuning"] * s, entry["centroid_weight"],
                   entry["pump_own_per_delta_prime"], entry["pump_neighbour_per_delta_prime"])

    def pump_matrix(self, n: int) -> np.ndarray:
        """C: own on the diagonal, neighbour off it."""
        return self.pump_neighbour * np.ones((n, n)) + (self.pump_own - self.pump_neighbour) * np.eye(n)


@dataclass(frozen=True)
class ExtendedParams:
    """The trimer, its singlets and the simulation's δ′ (which sets the pump coupling)."""

    trimer: TrimerParams
    singlets: tuple = field(default_factory=tuple)
    delta_prime: float = 0.1

    @property
    def n(self) -> int:
        """Number of resonators (3)."""
        return self.trimer.n

    @property
    def dof(self) -> int:
        """Resonators plus singlets."""
        return self.trimer.n + len(self.singlets)

    def as_array(self) -> np.ndarray:
        """The row :func:`reduced.ensemble.integrate_ensemble` takes: the trimer's
        (ε, δ, k, γ, α), then Ω², ε_z, g, h, δ′C_own, δ′C_nb per singlet."""
        rows = [[s.omega_ratio ** 2, s.epsilon, s.forcing, s.tuning,
                 self.delta_prime * s.pump_own, self.delta_prime * s.pump_neighbour]
                for s in self.singlets]
        return np.concatenate([self.trimer.as_array(), np.ravel(rows)])

    def pump_matrices(self) -> list[np.ndarray]:
        """δ′C of every singlet: the pump's coupling at this δ′ (own on the diagonal)."""
        return [s.pump_matrix(self.trimer.n) * self.delta_prime for s in self.singlets]

    def centroid_readout(self, y) -> np.ndarray:
        """The centroid displacements x_j + Σ_s w_s z_s of states ``y`` (positions first)."""
        n = self.trimer.n
        w = np.array([s.centroid_weight for s in self.singlets])
        return y[:n] + np.tensordot(w, y[n:self.dof], axes=(0, 0))

    def scaled(self, factor: float) -> "ExtendedParams":
        """The same plate pumped ``factor`` times harder: δ and δ′ scaled together."""
        return ExtendedParams(self.trimer.with_(delta=self.trimer.delta * factor), self.singlets,
                              self.delta_prime * factor)


class ExtendedModel:
    """The equations of the module docstring as a :class:`dynamics.SecondOrderModel`."""

    def __init__(self, params: ExtendedParams):
        p, n, m = params.trimer, params.trimer.n, len(params.singlets)
        self.params, self.n = params, n + m
        self._trimer = TrimerModel(p)
        self._c = params.pump_matrices()
        self.mass = np.eye(n + m)
        self.damping = np.diag([p.epsilon] * n + [s.epsilon for s in params.singlets])
        self.mass_damping, self.inertia_correction = None, None
        self.norm_weights = np.ones(n + m)
        self._gamma, self._betas = p.gamma_value, p.betas      # not recomputed per call

    def _pump(self, t):
        return np.cos(self._gamma * t + self._betas)

    def force(self, q, t: float) -> np.ndarray:
        """f(q, t) of the module docstring."""
        n = self.params.trimer.n
        x, f = q[:n], np.empty(self.n)
        f[:n] = self._trimer.force(x, t)
        cj = self._pump(t)
        for i, (s, c) in enumerate(zip(self.params.singlets, self._c)):
            z = q[n + i]
            f[:n] += 4 * s.forcing * z * x ** 2 + (2 / 3) * s.tuning * z * z * x + (cj @ c) * z
            f[n + i] = (s.omega_ratio ** 2 * z + (4 / 3) * s.forcing * np.sum(x ** 3)
                        + (2 / 3) * s.tuning * z * np.sum(x ** 2) + cj @ (c @ x))
        return f

    def tangent(self, q, t: float) -> np.ndarray:
        """∂f/∂q (exact)."""
        n = self.params.trimer.n
        x, jac = q[:n], np.zeros((self.n, self.n))
        jac[:n, :n] = self._trimer.tangent(x, t)
        cj = self._pump(t)
        for i, (s, c) in enumerate(zip(self.params.singlets, self._c)):
            z, k = q[n + i], n + i
            jac[:n, :n] += np.diag(8 * s.forcing * z * x + (2 / 3) * s.tuning * z * z)
            jac[:n, k] = 4 * s.forcing * x ** 2 + (4 / 3) * s.tuning * z * x + cj @ c
            jac[k, :n] = 4 * s.forcing * x ** 2 + (4 / 3) * s.tuning * z * x + cj @ c
            jac[k, k] = s.omega_ratio ** 2 + (2 / 3) * s.tuning * np.sum(x ** 2)
        return jac


def orbit_problem(params: ExtendedParams) -> OrbitProblem:
    """The chiral orbit over T/6: (S x)_j = −x_{j+1}, S z = −z (z moves at 3ω)."""
    n, m = params.trimer.n, len(params.singlets)
    s = np.zeros((n + m, n + m))
    s[:n, :n] = chiral_symmetry(n)
    s[n:, n:] = -np.eye(m)
    return OrbitProblem(ExtendedModel(params), 2 * 2 * np.pi / params.trimer.gamma_value, s, 2 * n)


@dataclass(frozen=True)
class ExtendedFamily(ShootingFamily):
    """The extended model's chiral orbits along ``parameter``
    (:class:`dynamics.orbits.OrbitFamily`): ``delta-prime`` scales the pump (δ and δ′
    together, :meth:`ExtendedParams.scaled`), ``detuning`` sets γ/2ω, ``q-factor`` the
    resonators' ω/ε (the singlets keep their damping). Read out at the centroids
    x_j + Σ w_z z (lengths in R*)."""

    params: ExtendedParams
    parameter: str = "delta-prime"
    guess: np.ndarray | None = None
    name = "extended"

    def __post_init__(self):
        check_parameter(self.parameter)

    @property
    def value(self) -> float:
        """The parameter's current value (δ′ for ``delta-prime``)."""
        if self.parameter == "delta-prime":
            return self.params.delta_prime
        return parameter_value(self.params.trimer, self.parameter)

    def with_parameter(self, value: float) -> "ExtendedFamily":
        """The model with the parameter set to ``value`` (the same start)."""
        p, t = self.params, self.params.trimer
        if self.parameter == "delta-prime":
            return replace(self, params=p.scaled(float(value) / p.delta_prime))
        if self.parameter == "detuning":
            return replace(self, params=replace(p, trimer=t.with_(gamma=2 * t.omega * float(value))))
        return replace(self, params=replace(p, trimer=t.with_(epsilon=t.omega / float(value))))

    def problem(self) -> OrbitProblem:
        """:func:`orbit_problem`."""
        return orbit_problem(self.params)

    def start(self) -> np.ndarray:
        """``guess``, else the trimer's averaged fixed point with the singlets at rest."""
        if self.guess is not None:
            return self.guess
        n, m = self.params.trimer.n, len(self.params.singlets)
        g = averaged_guess(self.params.trimer)
        return np.concatenate([g[:n], np.zeros(m), g[n:], np.zeros(m)])

    def readout(self, orbit, samples: int = 2048) -> OrbitReadout:
        """The centroids x_j + Σ w_z z over one period (lengths in R*; the orbit's own
        parameters)."""
        params = orbit.problem.model.params
        return read_orbit(orbit, params.centroid_readout, params.trimer.gamma_value / 2, "1",
                          samples)


def chiral_steady_state(params: ExtendedParams, start=None):
    """(orbit, centroid amplitude) of the chiral state, from the trimer's averaged fixed
    point (z at rest) unless ``start`` is given."""
    family = ExtendedFamily(params, guess=start)
    orbit = family.solve()
    return orbit, float(np.mean(family.readout(orbit).amplitude))


def predict_ratio(params: ExtendedParams, factor: float, steps: int = 10) -> dict:
    """R*(factor·δ′)/R*(δ′) of the chiral state, following the branch in ``steps`` equal
    steps of the pump (δ and δ′ together) from the fitted one."""
    family = ExtendedFamily(params)
    orbit = family.solve()
    r0 = r = float(np.mean(family.readout(orbit).amplitude))
    for k in range(1, steps + 1):
        step = ExtendedFamily(params.scaled(1 + (factor - 1) * k / steps))
        orbit = step.solve(orbit.z0)
        r = float(np.mean(step.readout(orbit).amplitude))
    return {"ratio": r / r0, "amplitude_old": r0, "amplitude_new": r, "stable": orbit.stable}
