"""Linear response about a periodic state by Hill's method: transmission and noise.

Linearised about a T-periodic state x*(t) (the zero state, a chiral or a non-chiral
orbit), a model M ẍ + C ẋ + f(x, t) = F(t) obeys

    M δẍ + C δẋ + K(t) δx = b e^{iωt},    K(t) = ∂f/∂x(x*(t), t) = Σ_k K_k e^{ikΩt},

Ω = 2π/T. Its steady response is δx = Σ_n X_n e^{i(ω + nΩ)t}: the drive at ω and its
sidebands at ω + nΩ, coupled by the pump and the orbit through K_k. Balancing each
exponential gives Hill's system, one block row per sideband n,

    [−(ω + nΩ)² M + i(ω + nΩ) C] X_n + Σ_m K_{n−m} X_m = b δ_{n0},

truncated to |n| ≤ H. For a pumped ring with the w → −w symmetry K(t) holds even
harmonics of Ω = Γ/2 only (the pump at Γ, the orbit's squares): then only even n couple
to the drive, and only they are kept (:attr:`HillSystem.harmonics`).

The same matrix gives the thermomechanical noise. Force noise consistent with the
damping (fluctuation–dissipation, ⟨F(t) F(t′)ᵀ⟩ = 2 k_B T C δ(t − t′)) is white, so the
time-averaged one-sided displacement PSD of the cyclostationary response at ν is

    S(ν) = (2 k_B T / π) Σ_n G_n(ν) C G_n(ν)ᴴ,

G_n(ν) the response at ν to a force at ν + nΩ (row block 0 of the inverse Hill matrix):
the pump folds the noise of every sideband onto ν (amplification, squeezing). At a constant
K it is the familiar Σ |G(ν)|² and integrates to equipartition, ⟨x xᵀ⟩ = k_B T K⁻¹.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .protocol import SecondOrderModel, as_dense

PARITY_TOLERANCE = 1e-12
"""Odd Fourier coefficients of K(t) this small against K_0 are round-off: only even
sidebands are kept then."""


@dataclass(frozen=True)
class PeriodicStiffness:
    """K(t) = Σ_k K_k e^{ikΩt} (absolute time t), k = −L … L.

    Attributes
    ----------
    coefficients
        K_k stacked as (2L + 1, n, n), k = −L first.
    omega
        Ω = 2π/T (rad per time unit).
    """

    coefficients: np.ndarray
    omega: float

    @property
    def order(self) -> int:
        """L, the highest harmonic held."""
        return (self.coefficients.shape[0] - 1) // 2

    def __getitem__(self, k: int) -> np.ndarray:
        """K_k (zero beyond the order held)."""
        if abs(k) > self.order:
            return np.zeros(self.coefficients.shape[1:], dtype=complex)
        return self.coefficients[k + self.order]

    def even(self) -> bool:
        """Whether every odd K_k vanishes to :data:`PARITY_TOLERANCE` of K_0."""
        scale = np.abs(self[0]).max()
        odd = [np.abs(self[k]).max() for k in range(1, self.order + 1, 2)]
        return not odd or max(odd) <= PARITY_TOLERANCE * scale


def periodic_stiffness(model: SecondOrderModel, period: float, positions=None,
                       t0: float = 0.0, order: int = 16,
                       samples: int | None = None) -> PeriodicStiffness:
    """The Fourier coefficients K_k, |k| ≤ ``order``, of K(t) = ``model.tangent``(x*(t), t)
    over one period T from ``t0``.

    Parameters
    ----------
    model
        Any :class:`~dynamics.protocol.SecondOrderModel` with a dense-able tangent.
    period
        T, the state's period (the pump's 2π/Γ for the zero state, an orbit's 4π/Γ).
    positions
        ``positions(t)``: the state's positions x*(t) as columns for an array of times;
        None for the zero state.
    samples
        Points of the period K(t) is sampled at (default 4·order + 8: no aliasing of the
        kept harmonics while K's spectrum decays past them).
    """
    t = sample_times(period, order, t0, samples)
    n = model.mass.shape[0]
    x = np.zeros((n, len(t))) if positions is None else np.asarray(positions(t))
    k_t = np.stack([as_dense(model.tangent(x[:, j], t[j])) for j in range(len(t))])
    return fourier_stiffness(k_t, t, period, order)


def sample_times(period: float, order: int, t0: float = 0.0,
                 samples: int | None = None) -> np.ndarray:
    """Evenly spaced times of one period from ``t0`` at which K(t) is sampled for its
    harmonics up to ``order`` (default 4·order + 8 of them)."""
    samples = samples or 4 * order + 8
    return t0 + period * np.arange(samples) / samples


def fourier_stiffness(k_t: np.ndarray, t: np.ndarray, period: float,
                      order: int) -> PeriodicStiffness:
    """K_k, |k| ≤ ``order``, of K(t) from its samples ``k_t`` (len(t), n, n) at the evenly
    spaced times ``t`` of one period T (:func:`sample_times`)."""
    omega = 2 * np.pi / period
    ks = np.arange(-order, order + 1)
    turns = np.exp(-1j * omega * np.outer(ks, t)) / len(t)      # e^{−ikΩt_j}/N
    return PeriodicStiffness(np.einsum("kj,jab->kab", turns, k_t), omega)


def in_sideband_zero(columns: np.ndarray, harmonics) -> np.ndarray:
    """``columns`` (n, k) as right-hand sides of Hill's system: in the block of sideband 0
    of the sidebands ``harmonics``, zero elsewhere."""
    n = columns.shape[0]
    out = np.zeros((len(harmonics) * n, columns.shape[1]), dtype=complex)
    i = list(harmonics).index(0) * n
    out[i:i + n] = columns
    return out


@dataclass(frozen=True)
class LinearResponse:
    """The response at each centroid (read-out row) to a unit force on each load.

    Attributes
    ----------
    omega
        Drive frequencies ω (rad per time unit), shape (P,).
    sidebands
        The sideband orders n kept; the response at ω + nΩ.
    transfer
        Complex response, shape (P, len(sidebands), n_out, n_in): read-out j at
        ω + n Ω per unit force on load i at ω.
    """

    omega: np.ndarray
    sidebands: tuple[int, ...]
    transfer: np.ndarray

    @property
    def direct(self) -> np.ndarray:
        """The response at the drive frequency itself, (P, n_out, n_in): S_ji(ω)."""
        return self.transfer[:, self.sidebands.index(0)]


@dataclass(frozen=True)
class HillSystem:
    """Hill's system of a model linearised about a periodic state (module docstring).

    Attributes
    ----------
    mass, damping
        M and C, dense (n, n).
    stiffness
        K(t)'s Fourier coefficients (:func:`periodic_stiffness`).
    harmonics
        The sideband orders n kept, |n| ≤ H (even ones only where K(t) has no odd
        harmonic).
    """

    mass: np.ndarray
    damping: np.ndarray
    stiffness: PeriodicStiffness
    harmonics: tuple[int, ...]

    @classmethod
    def about(cls, model: SecondOrderModel, period: float, positions=None, t0: float = 0.0,
              harmonics: int = 8, samples: int | None = None) -> "HillSystem":
        """Hill's system of ``model`` about the state ``positions`` (None: the zero state)
        of period T from ``t0``, with sidebands |n| ≤ ``harmonics``."""
        if harmonics < 0:
            raise ValueError(f"harmonics must be non-negative, got {harmonics}")
        stiffness = periodic_stiffness(model, period, positions, t0,
                                       cls.stiffness_order(harmonics), samples)
        return cls.of_stiffness(model.mass, model.damping, stiffness, harmonics)

    @staticmethod
    def stiffness_order(harmonics: int) -> int:
        """The harmonics of K(t) that sidebands |n| ≤ ``harmonics`` couple through: 2H."""
        return max(2 * harmonics, 2)

    @classmethod
    def of_stiffness(cls, mass, damping, stiffness: PeriodicStiffness,
                     harmonics: int) -> "HillSystem":
        """Hill's system of M, C and K(t)'s coefficients with sidebands |n| ≤
        ``harmonics`` (even ones only where K(t) is even)."""
        step = 2 if stiffness.even() else 1
        kept = tuple(range(-(harmonics // step) * step, harmonics + 1, step))
        return cls(as_dense(mass), as_dense(damping), stiffness, kept)

    @property
    def n(self) -> int:
        """Number of positions."""
        return self.mass.shape[0]

    @cached_property
    def coupling(self) -> np.ndarray:
        """The ω-independent part: blocks K_{n−m} of the sidebands kept."""
        hs = self.harmonics
        return np.block([[self.stiffness[hn - hm] for hm in hs] for hn in hs])

    def matrices(self, omegas) -> np.ndarray:
        """Hill's matrices at the drive frequencies ω, (P, N, N): the coupling plus
        −(ω + nΩ)² M + i(ω + nΩ) C on the diagonal blocks."""
        n, s = self.n, len(self.harmonics)
        nu = np.asarray(omegas, float)[:, None] + self.stiffness.omega * np.array(self.harmonics)
        a = np.repeat(self.coupling[None], nu.shape[0], axis=0)
        view = a.reshape(nu.shape[0], s, n, s, n)
        for r in range(s):
            view[:, r, :, r, :] += (-nu[:, r, None, None] ** 2 * self.mass
                                    + 1j * nu[:, r, None, None] * self.damping)
        return a

    def _solve(self, omegas, rhs: np.ndarray, adjoint: bool = False) -> np.ndarray:
        """Solutions (P, s, n, k) of A(ω) X = rhs (Aᴴ with ``adjoint``), in chunks."""
        n, s = self.n, len(self.harmonics)
        omegas = np.atleast_1d(np.asarray(omegas, float))
        chunk = max(1, int(2e7 // (s * n) ** 2))      # ~300 MB of matrices at most
        out = np.empty((len(omegas), s * n, rhs.shape[1]), dtype=complex)
        for i in range(0, len(omegas), chunk):
            a = self.matrices(omegas[i:i + chunk])
            if adjoint:
                a = a.conj().transpose(0, 2, 1)
            out[i:i + chunk] = np.linalg.solve(a, np.broadcast_to(rhs, (len(a),) + rhs.shape))
        return out.reshape(len(omegas), s, n, -1)

    def response(self, omegas, loads: np.ndarray, readout: np.ndarray) -> LinearResponse:
        """The read-outs' response at every sideband to a unit force on each load.

        Parameters
        ----------
        omegas
            Drive frequencies ω.
        loads
            (n, n_in): the generalised force of a unit drive on each input (columns).
        readout
            (n_out, n): the read-outs (rows) of a displacement.
        """
        omegas = np.atleast_1d(np.asarray(omegas, float))
        loads, readout = np.atleast_2d(loads), np.atleast_2d(readout)
        x = self._solve(omegas, in_sideband_zero(loads, self.harmonics))
        return LinearResponse(omegas, self.harmonics, np.einsum("on,psnk->psok", readout, x))

    def noise_psd(self, omegas, thermal_energy: float, readout: np.ndarray) -> np.ndarray:
        """One-sided displacement PSD of each read-out, (P, n_out), for force noise of
        ⟨F Fᵀ⟩ = 2 k_B T C δ(t − t′) (``thermal_energy`` = k_B T in the model's energy
        unit): S(ν) = (2 k_B T/π) Σ_n G_n C G_nᴴ, per unit of angular frequency."""
        readout = np.atleast_2d(readout)
        # row block 0 of R A⁻¹ is Yᴴ for Aᴴ Y = Rᴴ in block 0
        y = self._solve(omegas, in_sideband_zero(readout.conj().T, self.harmonics), True)
        psd = np.einsum("psnj,nm,psmj->pj", y.conj(), self.damping, y).real
        return 2 * thermal_energy / np.pi * psd
