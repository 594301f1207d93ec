"""The discrete trimer (and any ring of N oscillators): parameters and equations of motion.

eq:trimereom, with α restored as in eq:trimereomwithalpha:

    ẍ_j + ε ẋ_j + (1 + δ cos(γ t + β_j)) x_j + α x_j³ + k (2x_j − x_{j+1} − x_{j−1}) = 0,

β_j = 2π j / N for j = 0 … N−1 (the paper's j = 1, 2, 3 with β_j = 2π(j−1)/3; N = 3 is
the trimer). Time is in units of 1/Ω (the single-oscillator frequency), lengths in
units of 1/√α when α = 1. A state is ``y = (x_0 … x_{N−1}, v_0 … v_{N−1})``.
"""
from __future__ import annotations

import functools
from dataclasses import asdict, dataclass, replace

import numpy as np

from dynamics.ring import phase_step, pump_phases, pumped_doublet


@dataclass(frozen=True)
class TrimerParams:
    """Parameters of eq:trimereomwithalpha.

    Parameters
    ----------
    epsilon
        Linear damping ε.
    delta
        Modulation strength δ.
    k
        Nearest-neighbour coupling k.
    gamma
        Modulation frequency γ; ``None`` means resonance, γ = 2ω = 2√(1 + 3k)
        (for a ring of N, 2ω with ω the frequency of the travelling modes).
    alpha
        Cubic coefficient α (1 in the fully dimensionless eq:trimereom).
    n
        Number of oscillators in the ring (odd; 3 for the trimer).
    """

    epsilon: float = 0.01
    delta: float = 0.1
    k: float = 1.0
    gamma: float | None = None
    alpha: float = 1.0
    n: int = 3

    def __post_init__(self):
        if self.n < 3 or self.n % 2 == 0:
            raise ValueError(f"a chiral ring needs an odd number n >= 3 of oscillators, got {self.n}")
        for name in ("epsilon", "delta", "k", "alpha"):
            v = getattr(self, name)
            if not np.isfinite(v):
                raise ValueError(f"{name} must be finite, got {v}")
        if self.epsilon < 0 or self.delta < 0 or self.k < 0:
            raise ValueError("epsilon, delta and k must be non-negative")
        if self.alpha <= 0:
            raise ValueError(f"alpha must be positive, got {self.alpha}")
        if self.gamma is not None and not (np.isfinite(self.gamma) and self.gamma > 0):
            raise ValueError(f"gamma must be positive, got {self.gamma}")

    @property
    def mode_number(self) -> int:
        """m = (N − 1)/2: the travelling mode A_j ∝ e^{−2πimj/N} the modulation pumps
        (:func:`dynamics.ring.pumped_doublet`)."""
        return pumped_doublet(self.n)

    @property
    def phase_step(self) -> float:
        """Phase step −2πm/N of the amplified mode from oscillator j to j+1 (−2π/3 for N = 3)."""
        return phase_step(self.n)

    @property
    def omega(self) -> float:
        """Frequency of the amplified travelling mode, √(1 + 2k(1 − cos(2πm/N))) (√(1+3k) for N=3)."""
        if self.n == 3:  # exactly √(1 + 3k), free of the rounding of cos(2π/3)
            return float(np.sqrt(1 + 3 * self.k))
        return float(np.sqrt(1 + 4 * self.k * np.sin(np.pi * self.mode_number / self.n) ** 2))

    @property
    def gamma_value(self) -> float:
        """γ, resolved to 2ω at resonance."""
        return 2 * self.omega if self.gamma is None else float(self.gamma)

    @property
    def delta_gamma(self) -> float:
        """Δγ = γ − 2ω."""
        return self.gamma_value - 2 * self.omega

    @property
    def betas(self) -> np.ndarray:
        """Modulation phases β_j = 2πj/N (eq:betas, :func:`dynamics.ring.pump_phases`)."""
        return pump_phases(self.n)

    @staticmethod
    def coupling_for(omega: float, n: int = 3) -> float:
        """The k at which the amplified travelling mode of a ring of ``n`` has frequency
        ``omega`` (in units of Ω): ω² = 1 + 4k sin²(πm/N), i.e. k = (ω² − 1)/3 for the trimer."""
        m = pumped_doublet(n)
        if n == 3:
            return (omega ** 2 - 1) / 3
        return (omega ** 2 - 1) / (4 * np.sin(np.pi * m / n) ** 2)

    @classmethod
    def from_omega(cls, omega: float, **params) -> "TrimerParams":
        """The ring whose travelling mode rings at ``omega`` (ω = ω1/ω0 of a plate)."""
        n = params.get("n", 3)
        if not (np.isfinite(omega) and omega >= 1):
            raise ValueError(f"ω = {omega} < 1 is not a ring's travelling-mode frequency")
        return cls(k=cls.coupling_for(omega, n), **params)

    def with_(self, **changes) -> "TrimerParams":
        """A copy with ``changes``."""
        return replace(self, **changes)

    def to_dict(self) -> dict:
        """Every parameter, with γ resolved."""
        d = asdict(self)
        d["gamma"] = self.gamma_value
        return d

    def as_array(self) -> np.ndarray:
        """(ε, δ, k, γ, α): the row the ensemble integrator takes."""
        return np.array([self.epsilon, self.delta, self.k, self.gamma_value, self.alpha])


def oscillator_acceleration(t, phase, x, v, x_next, x_prev, epsilon, delta, k, gamma, alpha):
    """ẍ_j of eq:trimereomwithalpha for oscillator j with modulation phase β_j = ``phase``
    and ring neighbours ``x_next``, ``x_prev``: the one definition of the equations of
    motion. Plain arithmetic, so it broadcasts over numpy arrays and numba compiles it
    (:mod:`reduced.ensemble`)."""
    coupling = 2 * x - x_next - x_prev
    return (-(1 + delta * np.cos(gamma * t + phase)) * x - epsilon * v - alpha * x ** 3
            - k * coupling)


def trimer_rhs(t, y, params: TrimerParams):
    """Right-hand side of eq:trimereomwithalpha for one state (2N,) or a batch (2N, m).

    ``params`` may also be a dict of arrays broadcasting against the batch
    (keys epsilon, delta, k, gamma, alpha), for many parameter sets at once.
    """
    y = np.asarray(y)
    if isinstance(params, TrimerParams):
        eps, dlt, k, gam, alp, n = (params.epsilon, params.delta, params.k, params.gamma_value,
                                    params.alpha, params.n)
    else:
        eps, dlt, k, gam, alp = (np.asarray(params[key]) for key in
                                 ("epsilon", "delta", "k", "gamma", "alpha"))
        n = y.shape[0] // 2
    x, v = y[:n], y[n:]
    after, before, beta = _ring(n)
    beta = beta if y.ndim == 1 else beta.reshape((n,) + (1,) * (y.ndim - 1))
    a = oscillator_acceleration(t, beta, x, v, x[after], x[before], eps, dlt, k, gam, alp)
    return np.concatenate([v, a], axis=0)


@functools.lru_cache(maxsize=8)
def _ring(n: int) -> tuple:
    """(j + 1, j − 1 mod N, β_j) of a ring of ``n``, read-only: once, not per right-hand side."""
    out = np.roll(np.arange(n), -1), np.roll(np.arange(n), 1), pump_phases(n)
    for a in out:
        a.flags.writeable = False
    return out


class TrimerModel:
    """eq:trimereomwithalpha as a :class:`dynamics.SecondOrderModel`: M = I, C = εI,
    f(x, t) the stiffness, cubic and coupling forces (from :func:`oscillator_acceleration`)."""

    def __init__(self, params: TrimerParams):
        n = params.n
        self.params = params
        self.mass, self.damping = np.eye(n), params.epsilon * np.eye(n)
        self.mass_damping, self.inertia_correction = params.epsilon, None
        self.norm_weights = np.ones(n)
        self._ring = 2 * np.eye(n) - np.roll(np.eye(n), 1, axis=1) - np.roll(np.eye(n), -1, axis=1)
        # what force needs at every call, once: an explicit integration of a few oscillators
        # spends its time in the call's overhead (np.roll alone was 60 % of it)
        self._next, self._prev, _ = _ring(n)
        self._betas, self._gamma = params.betas, params.gamma_value

    def force(self, x, t: float) -> np.ndarray:
        """f(x, t) = (1 + δ cos(γt + β_j)) x_j + α x_j³ + k (2x_j − x_{j+1} − x_{j−1})."""
        p = self.params
        x = np.asarray(x)
        beta = self._betas if x.ndim == 1 else self._betas.reshape((p.n,) + (1,) * (x.ndim - 1))
        return -oscillator_acceleration(t, beta, x, 0.0, x[self._next], x[self._prev], 0.0,
                                        p.delta, p.k, self._gamma, p.alpha)

    def ports(self, drive_shape: str = "oscillator"):
        """Each oscillator driven and read directly (:class:`dynamics.drive.Ports`; the
        ring has no other ``drive_shape``)."""
        from dynamics.drive import Ports

        if drive_shape != "oscillator":
            raise ValueError(f"the ring's oscillators are driven directly, not by "
                             f"'{drive_shape}'")
        return Ports(np.eye(self.params.n), np.eye(self.params.n), "1", "1", "oscillator")

    def tangent(self, x, t: float) -> np.ndarray:
        """∂f/∂x = diag(1 + δ cos(γt + β_j) + 3α x_j²) + k (2I − P − Pᵀ)."""
        p = self.params
        return np.diag(1 + p.delta * np.cos(p.gamma_value * t + p.betas)
                       + 3 * p.alpha * x ** 2) + p.k * self._ring


def linear_matrix(t: float, params: TrimerParams) -> np.ndarray:
    """J(t) of the linearised (α → 0) trimer, ẏ = J(t) y: the system Floquet theory treats."""
    n = params.n
    stiff = np.diag(1 + params.delta * np.cos(params.gamma_value * t + params.betas)) + params.k * (
        2 * np.eye(n) - np.roll(np.eye(n), 1, axis=1) - np.roll(np.eye(n), -1, axis=1))
    return np.block([[np.zeros((n, n)), np.eye(n)], [-stiff, -params.epsilon * np.eye(n)]])


def chiral_state(r: float, c: float, params: TrimerParams, t: float = 0.0) -> np.ndarray:
    """State of the ansatz eq:ansatz, A_j = (r/2) e^{i(c + j·phase_step)}, at time t.

    For the trimer x_j = r cos(ωt + c − 2πj/3), v_j = −ω r sin(ωt + c − 2πj/3)
    (eq:xvattractorx/v).
    """
    w = params.omega
    phase = w * t + c + params.phase_step * np.arange(params.n)
    return np.concatenate([r * np.cos(phase), -w * r * np.sin(phase)])


def complex_amplitudes(t, y, omega: float, n: int | None = None) -> np.ndarray:
    """A_j = ½ (x_j − i ẋ_j/ω) e^{−iωt} (inverse of eq:complexcoordspos/vel).

    ``y`` has shape (2N, …) with time on the last axis matching ``t``.
    """
    y = np.asarray(y)
    n = y.shape[0] // 2 if n is None else n
    return 0.5 * (y[:n] - 1j * y[n:] / omega) * np.exp(-1j * omega * np.asarray(t))
