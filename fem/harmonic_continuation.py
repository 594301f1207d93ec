"""The full plate's harmonic balance as a branch problem in δ′
(:class:`dynamics.continuation.BranchProblem`): the one continuation engine
(:func:`dynamics.continuation.continue_branch`) follows the plate's own branch with it.

The corrector is :func:`fem.harmonic_balance.solve_on_branch`, Newton–Krylov on the
hyperplane normal to the secant, which stays well posed where the branch turns back in
δ′ (the folds of the 1:3 loop, docs/steady_fem.md). Its coordinates are relative,
(x/‖x‖, δ′/δ′) with ‖·‖ the kinetic norm, in the whole state and not in a projection such
as the centroid fundamental: on the 1:3 loop the branch turns sharply in the
(fundamental, δ′) plane while its state changes smoothly (the mode-30 share grows), and a
hyperplane drawn in that plane nearly contains the branch there.
"""
from __future__ import annotations

import numpy as np

from .harmonic_balance import HarmonicBalance, HarmonicOrbit, solve_harmonic_balance, solve_on_branch


class HarmonicBranch:
    """The δ′ branch of ``problem``'s orbits: u the harmonic-balance unknowns x, p = δ′.

    Parameters
    ----------
    problem
        The harmonic balance at any δ′ (``problem.at(δ′)`` for another).
    tol
        The correctors' relative residual; tighter than a single solve's, so that the
        secants of short steps, whose turns decide the step, are not made of the
        correctors' error.
    max_iterations
        Newton iterations of a corrector before its step is shortened: from a good
        predictor it converges in 2–3, and a step that stalls costs more than a short one.
    max_contraction
        A corrector whose Newton step shrinks the residual by less than this stops there
        and its step is shortened (:func:`dynamics.newton_krylov.newton_krylov`): the loop
        run's rejected steps had cost 18–33 s each in six iterations that went nowhere.
    floquet_basis
        The M-orthonormal modes each point's Floquet multipliers are projected on, or None
        (no stability here).
    """

    def __init__(self, problem: HarmonicBalance, tol: float = 1e-9, max_iterations: int = 6,
                 floquet_basis=None, max_contraction: float = 0.5):
        self.problem, self.tol, self.max_iterations = problem, tol, max_iterations
        self.max_contraction = max_contraction
        self.floquet_basis = floquet_basis
        self.last: HarmonicOrbit | None = None      # the orbit the last corrector found

    def scales(self, u, p):
        """(‖x‖, δ′): the relative coordinates."""
        return self.problem.norm(u), p

    def inner(self, a, b) -> float:
        """The kinetic inner product ⟨a, M b⟩."""
        return float(a @ self.problem.mass_times(b))

    def correct(self, u, p, du, dp, scales):
        """:func:`~fem.harmonic_balance.solve_on_branch` from the predicted (x, δ′)."""
        orbit = solve_on_branch(self.problem.at(p), u, (du * scales[0], dp), tol=self.tol,
                                max_iterations=self.max_iterations,
                                max_contraction=self.max_contraction)
        self.last = orbit
        return orbit.x, orbit.problem.delta_prime, orbit.iterations

    def start(self, u, p):
        """The orbit at δ′ = p from ``u`` (Newton–Krylov at fixed δ′), its unknowns."""
        self.last = solve_harmonic_balance(self.problem.at(p), u, tol=self.tol)
        return self.last.x

    def stability(self, u, p):
        """(stable, Floquet multipliers) on ``floquet_basis``
        (:func:`fem.plate_floquet.floquet_multipliers`); (None, None) without one, where
        the caller takes the multipliers of the points it keeps itself."""
        if self.floquet_basis is None:
            return None, None
        from .plate_floquet import floquet_multipliers

        orbit = HarmonicOrbit(self.problem.at(p), u, np.nan, 0, [], 0, True, 0.0)
        mu = floquet_multipliers(orbit, self.floquet_basis)
        return bool(np.abs(mu).max() < 1), mu


def orbit_pair(first: HarmonicOrbit, second: HarmonicOrbit) -> tuple:
    """The engine's two start points ((x, δ′) pairs) of two orbits on the branch."""
    return tuple((o.x, o.problem.delta_prime) for o in (first, second))

