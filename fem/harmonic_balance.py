"""Periodic steady states of the full von Kármán plate by harmonic balance (AFT).

The pumped plate M ÿ + C ẏ + K_lin(t) y + f_nl(y) = 0 (:mod:`fem.vonkarman`) has the
pump period 2π/Γ, and f_nl is odd, so its parametric response at ω = Γ/2 holds the odd
harmonics of ω only (y(t + T/2) = −y(t), T = 2π/ω):

    y(t) = Σ_{h ∈ H} a_h cos(hωt) + b_h sin(hωt),   H = (1, 3, 5, 7, 9) by default.

The third harmonic carries the 1:3 internal resonance with the A1 singlet mode 30
(0.970·3ω1, docs/modal.md). Galerkin on the same functions gives the residual
R_i = (2/T) ∫ φ_i(t) r(t) dt. Its linear part is exact and sparse,
J_lin = Σ_m S_m ⊗ A_m (A_m ∈ {M, C, K0, K_c, K_s}, S_m small matrices of trigonometric
integrals); the stretching goes through the time domain (alternating frequency–time):
y at the samples of half a period (the other half is −y), f_nl there, projected back.
The in-plane field is condensed exactly at every sample, so it holds every even
harmonic, not a truncated set.

Newton–Krylov (:mod:`dynamics.newton_krylov`): the exact Jacobian acts through the
condensed tangent at the samples (:meth:`VonKarmanPlate.stretching_derivative`); the
Krylov solver is preconditioned by each harmonic's block of J_lin plus the geometric
stiffness of the sampled stretching resultants, factorised by PARDISO (LU), with the
blocks between neighbouring harmonics applied in one block Gauss–Seidel sweep
(:mod:`fem.harmonic_preconditioner`). It leaves out the condensed material part of the
stretching tangent, so a correction takes tens of Jacobian products, not the ~800 that
unpreconditioned shooting would (docs/steady_fem.md).

Time t = 0 is the pump's phase origin (:class:`fem.vonkarman.Modulation`).
"""
from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np
from scipy import sparse
from scipy.sparse.linalg import LinearOperator

from dynamics.bounds import NotConverged
from dynamics.newton_krylov import newton_krylov

from .harmonic_preconditioner import BlockGaussSeidel, preconditioner_matrix
from .units import NM_PER_UM
from .vonkarman import VonKarmanPlate

HARMONICS = (1, 3, 5, 7, 9)
"""Odd harmonics of ω = Γ/2 kept by default. On `paper` at δ′ = 0.2 the chiral amplitude
(the true maximum at the centroids) is 3.559074 / 3.563607 / 3.559733 / 3.559698 nm with
harmonics up to 5 / 7 / 9 / 11: a top harmonic of 7 is an outlier (its 7th harmonic comes
out 0.0040 nm against 0.0005 nm with 9 or 11 kept), 9 → 11 moves it 1e-5
(docs/steady_fem.md)."""


@dataclass(frozen=True)
class HarmonicBasis:
    """cos(hωt), sin(hωt) for h in ``harmonics`` (odd), and the AFT sampling.

    ``samples`` times over the half-period T/2 (the odd harmonics make the other half
    −y): a cubic of harmonics up to h_max holds harmonics up to 3h_max, which alias onto
    the kept ones unless the full period has more than 4h_max samples; the default
    2h_max + 2 half-period samples leave a margin.
    """

    omega: float
    harmonics: tuple = HARMONICS
    samples: int = 0

    def __post_init__(self):
        h = tuple(int(k) for k in self.harmonics)
        if not h or any(k < 1 or k % 2 == 0 for k in h) or len(set(h)) != len(h):
            raise ValueError(f"harmonics must be distinct odd positive integers, not {self.harmonics}")
        object.__setattr__(self, "harmonics", tuple(sorted(h)))
        need = 2 * max(h) + 1
        if self.samples == 0:
            object.__setattr__(self, "samples", 2 * max(h) + 2)
        elif self.samples < need:
            raise ValueError(f"{self.samples} half-period samples alias harmonic "
                             f"{3 * max(h)} onto the kept ones: use at least {need}")

    @property
    def size(self) -> int:
        """Number of basis functions (a cosine and a sine per harmonic)."""
        return 2 * len(self.harmonics)

    @property
    def period(self) -> float:
        """T = 2π/ω (µs)."""
        return 2 * np.pi / self.omega

    def values(self, t, derivative: int = 0) -> np.ndarray:
        """(len(t), size): the functions (or their ``derivative``-th time derivative) at t."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        cols = []
        for h in self.harmonics:
            w = h * self.omega
            c, s = np.cos(w * t), np.sin(w * t)
            # d/dt cos = −w sin, d/dt sin = w cos
            for _ in range(derivative):
                c, s = -w * s, w * c
            cols += [c, s]
        return np.column_stack(cols)

    def sample_times(self) -> np.ndarray:
        """The AFT samples over the half-period."""
        return np.arange(self.samples) * (0.5 * self.period / self.samples)

    def projector(self) -> np.ndarray:
        """W (samples, size) with coefficients = samples @ W for a field of the kept
        odd harmonics: (2/T)∫φ_i f over a full period, from the half-period samples."""
        return (2.0 / self.samples) * self.values(self.sample_times())

    def galerkin(self, weight) -> np.ndarray:
        """S[i, j] = (2/T)∫ φ_i(t) weight(t, j) dt, for ``weight`` t -> (len(t), size),
        by a uniform rule exact for these trigonometric polynomials."""
        n = 4 * max(self.harmonics) + 8
        t = np.arange(n) * (self.period / n)
        return (2.0 / n) * self.values(t).T @ weight(t)


class HarmonicBalance:
    """The harmonic-balance residual of a plate's periodic response and its Jacobian.

    Parameters
    ----------
    plate
        The von Kármán plate (its modulation gives Γ = 2ω, δ′ and the pump phase).
    harmonics, samples
        See :class:`HarmonicBasis`.
    delta_prime
        The modulation strength δ′ to balance at (default the plate's own): a continuation
        in δ′ reuses one plate, whose stretching does not depend on it.

    Unknowns: the coefficient vectors of the basis functions as the columns of an
    (n, size) array X, flattened column by column (``X.ravel(order="F")``).
    """

    @classmethod
    def of_modal(cls, model, harmonics=HARMONICS, delta_prime: float | None = None
                 ) -> "HarmonicBalance":
        """The harmonic balance of the full plate that the modal ``model``
        (:class:`fem.modal.ModalModel`) reduces, at its run's δ′ unless given."""
        return cls(model.sim.plate, harmonics, delta_prime=delta_prime)

    def __init__(self, plate: VonKarmanPlate, harmonics=HARMONICS, samples: int = 0,
                 delta_prime: float | None = None):
        mod = plate.modulation
        self.delta_prime = float(mod.delta_prime if delta_prime is None else delta_prime)
        if mod.gamma_rad_per_us <= 0:
            raise ValueError("harmonic balance needs a pumped plate (Γ > 0)")
        self.plate = plate
        self.basis = b = HarmonicBasis(0.5 * mod.gamma_rad_per_us, tuple(harmonics), samples)
        self.n = plate.operators.mass.shape[0]
        self.size = self.n * b.size
        self._e = b.values(b.sample_times())            # (samples, size)
        self._w = b.projector()
        phase, g = mod.phase, b.galerkin
        # J_lin = Σ_m S_m ⊗ A_m, kept as its small factors and applied as Σ_m A_m X S_mᵀ
        # (the kron products would hold 24M entries a side on `paper`: docs/performance.md)
        self._s = {name: _clean(s) for name, s in (
            ("mass", g(lambda t: b.values(t, 2))), ("damping", g(lambda t: b.values(t, 1))),
            ("k0", g(b.values)), ("k_cos", g(lambda t: np.cos(phase(t))[:, None] * b.values(t))),
            ("k_sin", g(lambda t: -np.sin(phase(t))[:, None] * b.values(t))))}

    def at(self, delta_prime: float) -> HarmonicBalance:
        """The same balance at another δ′, nothing reassembled (J_lin differs by
        (δ′ − δ′0)·pump: what a continuation in δ′ needs at every step)."""
        other = copy.copy(self)
        other.delta_prime = float(delta_prime)
        return other

    def linear_stiffness(self, t: float) -> sparse.csr_matrix:
        """K_lin(t) = K0 + δ′[cos(Γt + φ) K_c − sin(Γt + φ) K_s] at this problem's δ′."""
        p, g = self.plate, self.plate.modulation.phase(t)
        return (p.k_lin0 + self.delta_prime * (np.cos(g) * p.k_cos - np.sin(g) * p.k_sin)).tocsr()

    # --- fields in time ----------------------------------------------------------------
    def coefficients(self, x: np.ndarray) -> np.ndarray:
        """X (n, size) from the flat unknowns."""
        return np.asarray(x).reshape(self.n, self.basis.size, order="F")

    def at_samples(self, x: np.ndarray) -> np.ndarray:
        """y at the AFT samples, (n, samples)."""
        return self.coefficients(x) @ self._e.T

    def project(self, f: np.ndarray) -> np.ndarray:
        """Flat Galerkin coefficients of a field sampled at the AFT samples."""
        return (f @ self._w).ravel(order="F")

    def from_samples(self, t: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Flat unknowns of the kept harmonics fitted (least squares) to states y
        (n, len(t)) at times t: the start from a modal orbit or a transient."""
        e = self.basis.values(t)
        coef, *_ = np.linalg.lstsq(e, np.asarray(y).T, rcond=None)
        return coef.T.ravel(order="F")

    # --- residual and Jacobian -----------------------------------------------------------
    def _product(self, x: np.ndarray, names, weights) -> np.ndarray:
        """Σ weight·(S_m ⊗ A_m) x = vec(Σ weight·A_m X S_mᵀ) over the named operators."""
        ops, xc = self.plate.operators, self.coefficients(x)
        out = sum(w * (getattr(ops, m) @ xc) @ self._s[m].T for m, w in zip(names, weights))
        return out.ravel(order="F")

    def linear_times(self, x: np.ndarray, delta_prime: float | None = None) -> np.ndarray:
        """J_lin x: mass, damping, K0 and the pump (at another δ′ if given)."""
        d = self.delta_prime if delta_prime is None else float(delta_prime)
        return self._product(x, ("mass", "damping", "k0", "k_cos", "k_sin"), (1, 1, 1, d, d))

    def pump_times(self, x: np.ndarray) -> np.ndarray:
        """∂R/∂δ′ = (S_c ⊗ K_c + S_s ⊗ K_s) x: what a continuation in δ′ borders with."""
        return self._product(x, ("k_cos", "k_sin"), (1, 1))

    def residual(self, x: np.ndarray, delta_prime: float | None = None) -> np.ndarray:
        """R(x): the Galerkin residual of the equations of motion (at another δ′ if given)."""
        r = self.linear_times(x, delta_prime)
        if self.plate.nonlinear:
            r = r + self.project(self.plate.stretching_force(self.at_samples(x)))
        return r

    def scale(self, x: np.ndarray) -> float:
        """‖(S_K ⊗ K0) x‖: the elastic force the residual is measured against."""
        return float(np.linalg.norm(self.plate.operators.k0 @ self.coefficients(x) @ self._s["k0"].T))

    def jacobian(self, x: np.ndarray, delta_prime: float | None = None) -> LinearOperator:
        """∂R/∂x at x as an operator (exact: the condensed stretching tangent at the samples;
        at another δ′ if given)."""
        plate = self.plate
        y = self.at_samples(x)
        state = plate.stretching(y) if plate.nonlinear else None   # once, not per product

        def matvec(v):
            out = self.linear_times(v, delta_prime)
            if plate.nonlinear:
                out = out + self.project(plate.stretching_derivative(y, self.at_samples(v), state))
            return out
        return LinearOperator((self.size, self.size), matvec=matvec, dtype=float)

    def preconditioner_matrix(self, x: np.ndarray, reach: int | None = 0) -> sparse.csr_matrix:
        """The blocks of J_lin plus the geometric stiffness of the sampled stretching
        resultants N(t) between harmonics at most ``reach`` apart (None: all): block (i, j)
        is Σ_m S_m[i, j] A_m + K_geo of N̄_ij = (2/T)∫φ_iφ_j N dt
        (:mod:`fem.harmonic_preconditioner`); the default, 0, each harmonic's block
        alone (its cosine and sine coupled by the damping and, at the first harmonic, the
        pump)."""
        return preconditioner_matrix(self, x, reach)

    def preconditioner(self, x: np.ndarray):
        """A solve with the preconditioner at x: each harmonic's block of
        :meth:`preconditioner_matrix` factorised (PARDISO without weighted matching: the
        Krylov solver corrects its solves), the blocks between neighbouring harmonics
        applied in one block Gauss–Seidel sweep
        (:class:`fem.harmonic_preconditioner.BlockGaussSeidel`)."""
        return BlockGaussSeidel(self, x).solve

    def norm(self, v: np.ndarray) -> float:
        """The kinetic (mass-weighted) norm of flat unknowns."""
        return float(np.sqrt(v @ self.mass_times(v)))

    def mass_times(self, v: np.ndarray) -> np.ndarray:
        """(I ⊗ M) v, flat: u @ mass_times(v) is the kinetic inner product of u and v."""
        return (self.plate.operators.mass @ self.coefficients(v)).ravel(order="F")


@dataclass(frozen=True)
class HarmonicOrbit:
    """A plate's periodic steady state from :func:`solve_harmonic_balance`."""

    problem: HarmonicBalance
    x: np.ndarray
    residual: float
    iterations: int
    krylov_iterations: list
    preconditioners: int
    converged: bool
    wall_s: float

    @property
    def coefficients(self) -> np.ndarray:
        """(n, size): the coefficient vector of each basis function."""
        return self.problem.coefficients(self.x)

    def sample(self, t) -> np.ndarray:
        """y(t) in free coordinates, (n, len(t))."""
        return self.coefficients @ self.problem.basis.values(t).T

    def state(self, t: float = 0.0):
        """(y, ẏ, ÿ) at time t: the start of a transient that continues the orbit."""
        c, b = self.coefficients, self.problem.basis
        return tuple((c @ b.values(t, k).T)[:, 0] for k in range(3))

    def centroid_traces_nm(self, t) -> np.ndarray:
        """w at the region centroids (nm), (3, len(t)): probed before it is sampled, so no
        mesh field over time is built."""
        return self._centroid_coefficients_nm() @ self.problem.basis.values(t).T

    def _centroid_coefficients_nm(self) -> np.ndarray:
        return (self.problem.plate.operators.probe @ self.coefficients) * NM_PER_UM

    def centroid_harmonics_nm(self) -> dict:
        """Amplitude |a_h + i b_h| of each kept harmonic at each region centroid (nm)."""
        c = self._centroid_coefficients_nm()
        return {int(h): np.hypot(c[:, 2 * i], c[:, 2 * i + 1]).tolist()
                for i, h in enumerate(self.problem.basis.harmonics)}


def solve_harmonic_balance(problem: HarmonicBalance, x0: np.ndarray, tol: float = 1e-7,
                           max_iterations: int = 20, progress=None) -> HarmonicOrbit:
    """Newton–Krylov on the harmonic-balance residual from the flat start ``x0``.

    Raises :class:`dynamics.bounds.NotConverged` when Newton does not converge.
    """
    res = newton_krylov(problem.residual, problem.jacobian, problem.preconditioner, x0,
                        scale=max(problem.scale(x0), 1e-300), tol=tol, norm=problem.norm,
                        max_iterations=max_iterations, progress=progress)
    if not res.converged:
        raise NotConverged(f"harmonic balance did not converge in {res.iterations} Newton "
                           f"iterations (relative residual {res.residual:.1e})")
    return HarmonicOrbit(problem, res.x, res.residual, res.iterations, res.krylov_iterations,
                         res.preconditioners, res.converged, res.wall_s)


def solve_on_branch(problem: HarmonicBalance, x0: np.ndarray, tangent, tol: float = 1e-7,
                    max_iterations: int = 12, max_contraction: float | None = None) -> HarmonicOrbit:
    """Pseudo-arclength corrector: the point of the δ′ branch on the hyperplane through
    (x0, δ′0 = ``problem.delta_prime``) normal to the branch tangent.

    ``tangent`` = (t_x, t_p), the branch's direction in relative coordinates
    (x/‖x0‖, δ′/δ′0), ‖·‖ the kinetic norm (:meth:`HarmonicBalance.norm`): t_x either a
    flat state (the direction in x, e.g. the secant between two branch points, in x's
    units) or a scalar, meaning t_x·x0 (along x0: a change of the state's size). The
    hyperplane is ⟨t_x, x − x0⟩/‖x0‖² + t_p(δ′ − δ′0)/δ′0 = 0. Unlike a corrector at fixed
    δ′ this one stays well posed at a fold, where the branch turns back in δ′. Unknowns
    (x, δ′), Newton–Krylov on R(x, δ′) = 0 and the hyperplane; the preconditioner is
    :meth:`HarmonicBalance.preconditioner` at x0 and δ′0, bordered by ∂R/∂δ′ and the
    constraint (block elimination); ``max_contraction`` as in
    :func:`dynamics.newton_krylov.newton_krylov`. Returns the orbit of a new problem at the
    δ′ found.
    """
    p0, n = problem.delta_prime, problem.size
    sc = max(problem.scale(x0), 1e-300)       # the constraint row weighs like a force
    tx, tp = tangent
    direction = float(tx) * x0 if np.ndim(tx) == 0 else np.asarray(tx, float)
    c = sc * problem.mass_times(direction) / problem.norm(x0) ** 2
    tp = sc * float(tp) / p0

    def residual(z):
        return np.append(problem.residual(z[:n], z[n]), c @ (z[:n] - x0) + tp * (z[n] - p0))

    def jacobian(z):
        jac, border = problem.jacobian(z[:n], z[n]), problem.pump_times(z[:n])

        def matvec(v):
            return np.append(jac @ v[:n] + v[n] * border, c @ v[:n] + tp * v[n])
        return LinearOperator((n + 1, n + 1), matvec=matvec, dtype=float)

    def preconditioner(z):
        solve = problem.preconditioner(z[:n])
        w = solve(problem.pump_times(z[:n]))
        schur = tp - c @ w

        def apply(r):
            y = solve(r[:n])
            s = (r[n] - c @ y) / schur
            return np.append(y - w * s, s)
        return apply

    z0 = np.append(x0, p0)
    res = newton_krylov(residual, jacobian, preconditioner, z0, scale=sc, tol=tol,
                        norm=lambda z: problem.norm(z[:n]), max_iterations=max_iterations,
                        max_contraction=max_contraction)
    if not res.converged:
        h = res.history
        why = f"its Newton step {res.iterations} shrank the residual by only " \
              f"{h[-1] / h[-2]:.2f}" if res.iterations < max_iterations else \
              f"it did not converge in {res.iterations} Newton iterations"
        raise NotConverged(f"the branch corrector stopped: {why} (relative residual "
                           f"{res.residual:.1e})")
    return HarmonicOrbit(problem.at(float(res.x[n])), res.x[:n], res.residual, res.iterations, res.krylov_iterations,
                         res.preconditioners, res.converged, res.wall_s)


def _clean(s: np.ndarray) -> np.ndarray:
    """Round-off of the trigonometric integrals set to exact zeros (keeps J_lin sparse)."""
    s = np.array(s, dtype=float)
    s[np.abs(s) < 1e-12 * max(1.0, np.abs(s).max())] = 0.0
    return s
