"""Inexact Newton with a preconditioned Krylov solver for large residuals R(x) = 0.

Written once for any residual whose Jacobian is only available as its action
(``jacobian(x)`` returns a :class:`scipy.sparse.linalg.LinearOperator`) and that has a
cheap approximate Jacobian to factorise (``preconditioner(x)`` returns a solve): the
harmonic balance of the full plate (:mod:`fem.harmonic_balance`). A Krylov solver
(scipy) solves each Newton correction to a relative tolerance that tightens as the
residual falls (Eisenstat–Walker, choice 2), so the first iterations are cheap and the
last ones quadratic; a step that raises the residual is halved (up to four times). The
preconditioner is rebuilt only when a correction needs more than ``refresh_after``
Jacobian products (a chord in the preconditioner, exact Newton in the Jacobian).

The solver is GCROT(m, k) (``gcrotmk``), which carries ``recycle`` vectors of the space
that converged slowest from one Newton step to the next (their images are recomputed
with the new Jacobian): the slow directions of the preconditioned plate Jacobian (near
resonance, near a fold) persist along a solve. On the `paper` continuation it takes
534 Jacobian products where GMRES(200) took 775, the points at the 1:3 loop 15.7 and
12.3 s against 26.9 and 17.1 s (docs/performance.md). ``recycle = 0`` is restarted GMRES.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse.linalg import LinearOperator, gcrotmk, gmres


@dataclass(frozen=True)
class NewtonKrylovResult:
    """A converged (or abandoned) Newton–Krylov solve."""

    x: np.ndarray
    residual: float                 # ‖R(x)‖ / scale at the end
    iterations: int                 # Newton iterations
    krylov_iterations: list = field(default_factory=list)   # Jacobian products per Newton step
    preconditioners: int = 0        # factorisations built
    converged: bool = False
    wall_s: float = 0.0
    history: list = field(default_factory=list)             # relative residual per iterate


def newton_krylov(residual, jacobian, preconditioner, x0: np.ndarray, scale: float,
                  tol: float = 1e-10, step_tol: float = 1e-9, norm=None,
                  max_iterations: int = 20, restart: int = 60, max_krylov: int = 600,
                  refresh_after: int = 60, recycle: int = 10, max_contraction: float | None = None,
                  progress=None) -> NewtonKrylovResult:
    """Solve R(x) = 0 from ``x0``.

    Parameters
    ----------
    residual
        x -> R(x).
    jacobian
        x -> LinearOperator of ∂R/∂x at x.
    preconditioner
        x -> a function solving P y = b, P ≈ ∂R/∂x at x.
    scale
        The size residuals are measured against (``residual`` reports ‖R‖/scale).
    tol, step_tol
        Converged when ‖R‖ ≤ tol·scale, or when a Newton step the Krylov solver solved changes x
        by less than step_tol·‖x‖ (in ``norm``): the residual's floor is the round-off of
        the stiff operator it is made of.
    norm
        The norm of steps and states (default Euclidean).
    restart, max_krylov
        Inner iterations of a cycle, and Jacobian products a correction may take.
    refresh_after
        Rebuild the preconditioner at the current x when a correction needed more
        Jacobian products.
    recycle
        Krylov vectors carried between Newton steps (GCROT(restart, recycle)); 0: GMRES.
    max_contraction
        Give up (not converged) after a Newton step that shrinks the residual by less
        than this factor, Deuflhard's contraction monitor: from a start inside Newton's
        reach the residual falls fast (every corrector of the `paper` loop run that
        converged did so by ≤ 0.22 a step, the three that failed by 0.89–1.0 on their
        first), and a continuation does better with a shorter step than with more
        iterations. None: never.
    progress
        Called with (iteration, relative residual, Jacobian products) after each step.
    """
    t_wall = time.perf_counter()
    norm = np.linalg.norm if norm is None else norm
    x = np.array(x0, dtype=float)
    r = residual(x)
    history = [float(np.linalg.norm(r) / scale)]
    solve_p, built = preconditioner(x), 1
    krylov, eta, converged, it, carried = [], 1e-3, history[-1] <= tol, 0, []
    while not converged and it < max_iterations:
        it += 1
        jac = _Counted(jacobian(x))
        m = LinearOperator(jac.shape, matvec=solve_p, dtype=float)
        cycles = max(1, max_krylov // restart)
        if recycle:
            carried = [(None, u) for _, u in carried]    # C = J U again with this J
            dx, info = gcrotmk(jac, -r, rtol=eta, atol=0.0, maxiter=cycles, M=m, m=restart,
                               k=recycle, CU=carried)
        else:
            dx, info = gmres(jac, -r, rtol=eta, restart=restart, maxiter=cycles, M=m)
        count = jac.products
        krylov.append(count)
        dx, x, r = _backtracked(residual, x, dx, r)
        history.append(float(np.linalg.norm(r) / scale))
        if progress:
            progress(it, history[-1], count)
        small_step = info == 0 and norm(dx) <= step_tol * norm(x)
        converged = history[-1] <= tol or small_step
        if converged or (max_contraction is not None
                         and history[-1] > max_contraction * history[-2]):
            break
        # Eisenstat–Walker choice 2: η = 0.9 (‖R_k‖/‖R_{k−1}‖)², kept from falling too fast,
        # and never tighter than the tolerance asks: a step solved to η leaves about
        # η‖R_k‖, so η = tol/(2‖R_k‖) already ends below tol (Kelley's safeguard against
        # over-solving the last step)
        eta = float(np.clip(max(0.9 * (history[-1] / history[-2]) ** 2,
                                0.5 * tol / history[-1]), 1e-6, 1e-2))
        if count > refresh_after or info != 0:
            solve_p, built = preconditioner(x), built + 1
    return NewtonKrylovResult(x, history[-1], it, krylov, built, bool(converged),
                              time.perf_counter() - t_wall, history)


def _backtracked(residual, x, dx, r):
    """(step taken, new x, its residual): ``dx`` halved while it raises the residual (far
    from the root, at a fold), at most four times."""
    lam, r_old = 1.0, np.linalg.norm(r)
    while True:
        trial = x + lam * dx
        r_trial = residual(trial)
        if np.linalg.norm(r_trial) < r_old or lam < 1 / 16:
            return lam * dx, trial, r_trial
        lam *= 0.5


class _Counted(LinearOperator):
    """A Jacobian that counts its products (the cost of a correction)."""

    def __init__(self, jac):
        super().__init__(dtype=float, shape=jac.shape)
        self.jac, self.products = jac, 0

    def _matvec(self, v):
        self.products += 1
        return self.jac @ v
