"""Inexact Newton with preconditioned GMRES for large residuals R(x) = 0.

Written once for any residual whose Jacobian is only available as its action
(``jacobian(x)`` returns a :class:`scipy.sparse.linalg.LinearOperator`) and that has a
cheap approximate Jacobian to factorise (``preconditioner(x)`` returns a solve): the
harmonic balance of the full plate (:mod:`fem.harmonic_balance`). GMRES (scipy) solves
each Newton correction to a relative tolerance that tightens as the residual falls
(Eisenstat–Walker, choice 2), so the first iterations are cheap and the last ones
quadratic; a step that raises the residual is halved (up to four times). The
preconditioner is rebuilt only when GMRES needs more than ``refresh_after`` iterations
(a chord in the preconditioner, exact Newton in the Jacobian).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse.linalg import LinearOperator, gmres


@dataclass(frozen=True)
class NewtonKrylovResult:
    """A converged (or abandoned) Newton–Krylov solve."""

    x: np.ndarray
    residual: float                 # ‖R(x)‖ / scale at the end
    iterations: int                 # Newton iterations
    krylov_iterations: list = field(default_factory=list)   # GMRES iterations per Newton step
    preconditioners: int = 0        # factorisations built
    converged: bool = False
    wall_s: float = 0.0
    history: list = field(default_factory=list)             # relative residual per iterate


def newton_krylov(residual, jacobian, preconditioner, x0: np.ndarray, scale: float,
                  tol: float = 1e-10, step_tol: float = 1e-9, norm=None,
                  max_iterations: int = 20, restart: int = 200, max_krylov: int = 600,
                  refresh_after: int = 60, progress=None) -> NewtonKrylovResult:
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
        Converged when ‖R‖ ≤ tol·scale, or when a Newton step that GMRES solved changes x
        by less than step_tol·‖x‖ (in ``norm``): the residual's floor is the round-off of
        the stiff operator it is made of.
    norm
        The norm of steps and states (default Euclidean).
    refresh_after
        Rebuild the preconditioner at the current x when GMRES needed more iterations.
    progress
        Called with (iteration, relative residual, GMRES iterations) after each step.
    """
    t_wall = time.perf_counter()
    norm = np.linalg.norm if norm is None else norm
    x = np.array(x0, dtype=float)
    r = residual(x)
    history = [float(np.linalg.norm(r) / scale)]
    solve_p, built = preconditioner(x), 1
    krylov, eta, converged, it = [], 1e-3, history[-1] <= tol, 0
    while not converged and it < max_iterations:
        it += 1
        jac = jacobian(x)
        count = _Counter()
        m = LinearOperator(jac.shape, matvec=solve_p, dtype=float)
        dx, info = gmres(jac, -r, rtol=eta, restart=restart, maxiter=max(1, max_krylov // restart),
                         M=m, callback=count, callback_type="pr_norm")
        krylov.append(count.n)
        # backtrack while the step raises the residual (far from the root, at a fold)
        lam, r_old = 1.0, np.linalg.norm(r)
        while True:
            trial = x + lam * dx
            r_trial = residual(trial)
            if np.linalg.norm(r_trial) < r_old or lam < 1 / 16:
                break
            lam *= 0.5
        dx, x, r = lam * dx, trial, r_trial
        history.append(float(np.linalg.norm(r) / scale))
        if progress:
            progress(it, history[-1], count.n)
        small_step = info == 0 and norm(dx) <= step_tol * norm(x)
        converged = history[-1] <= tol or small_step
        if converged:
            break
        # Eisenstat–Walker choice 2: η = 0.9 (‖R_k‖/‖R_{k−1}‖)², kept from falling too fast,
        # and never tighter than the tolerance asks: a step solved to η leaves about
        # η‖R_k‖, so η = tol/(2‖R_k‖) already ends below tol (Kelley's safeguard against
        # over-solving the last step)
        eta = float(np.clip(max(0.9 * (history[-1] / history[-2]) ** 2,
                                0.5 * tol / history[-1]), 1e-6, 1e-2))
        if count.n > refresh_after or info != 0:
            solve_p, built = preconditioner(x), built + 1
    return NewtonKrylovResult(x, history[-1], it, krylov, built, bool(converged),
                              time.perf_counter() - t_wall, history)


class _Counter:
    """GMRES's callback: counts its iterations."""

    def __init__(self):
        self.n = 0

    def __call__(self, _):
        self.n += 1
