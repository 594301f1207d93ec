"""Pseudo-arclength continuation of the full plate's harmonic balance in δ′.

The full plate follows its own branch: a secant predictor from its last two points, the
corrector :func:`fem.harmonic_balance.solve_on_branch` on the hyperplane normal to that
secant, which stays well posed where the branch turns back in δ′ (the folds of the 1:3
loop, docs/steady_fem.md). Steps and turns are measured in the relative coordinates
(x/‖x‖, δ′/δ′), ‖·‖ the kinetic norm, in the whole state and not in a projection such as
the centroid fundamental: on the 1:3 loop the branch turns sharply in the (fundamental,
δ′) plane while its state changes smoothly (the mode-30 share grows), and a hyperplane
drawn in that plane nearly contains the branch there. A step is accepted when its
corrector converges and the branch turns by less than ``max_turn_rad`` over it; otherwise
it is shortened (to a quarter when the corrector stalls; towards half the largest turn when
it turned too far). After an accepted step it grows towards a turn of half the largest (at
most doubling).

The turn over a step is the angle θ between the last secant (length s₀) and the new one
(length s), scaled to the new step: θ·2s/(s₀ + s), the curvature 2θ/(s₀ + s) times s.
θ itself does not vanish as s → 0: a secant is a chord, and the angle between a long last
chord and the tangent at its end is the branch's turn over half that chord. Limiting θ
instead stopped the `coarse` run 0.05 → 0.25 at the sharp upper fold of the 1:3 loop:
after the secant from δ′ 0.21169 to 0.21407, every step down to 3.5e-6 was rejected for an
angle of 0.34 rad.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fem.harmonic_balance import HarmonicOrbit, solve_on_branch


@dataclass(frozen=True)
class BranchStep:
    """One accepted point of :func:`continue_harmonic_balance`: its orbit, its distance
    from the last point (relative coordinates) and the steps rejected before it (each a
    one-line reason)."""

    orbit: HarmonicOrbit
    step: float
    rejected: list = field(default_factory=list)


class BranchStopped(RuntimeError):
    """No step of the continuation was accepted; ``reasons``: each rejected step's."""

    def __init__(self, reasons: list):
        super().__init__(reasons[-1] if reasons else "no step accepted")
        self.reasons = reasons


def _secant(a: HarmonicOrbit, b: HarmonicOrbit) -> tuple[np.ndarray, float, float]:
    """(Δx, Δδ′, length) from a to b, the length in b's relative coordinates."""
    dx, dp = b.x - a.x, b.problem.delta_prime - a.problem.delta_prime
    return dx, dp, float(np.hypot(b.problem.norm(dx) / b.problem.norm(b.x),
                                  dp / b.problem.delta_prime))


def continue_harmonic_balance(prev: HarmonicOrbit, last: HarmonicOrbit, step: float,
                              bounds: tuple, max_points: int, max_turn_rad: float = 0.3,
                              min_step: float | None = None, max_iterations: int = 6,
                              tol: float = 1e-9):
    """Yield :class:`BranchStep`\\ s along the δ′ branch through the orbits ``prev`` and
    ``last``, in the direction from ``prev`` to ``last``.

    Parameters
    ----------
    step
        The largest step, in relative coordinates (x/‖x‖, δ′/δ′).
    bounds
        (δ′_min, δ′_max): the last point yielded is the first one outside.
    max_points
        At most this many points are yielded.
    max_turn_rad
        A step over which the branch turns by more than this is shortened (the turn: the
        angle between the last secant and the new one, scaled to the new step's length).
    min_step
        Give up when the step falls below this (default step·1e-5): the folds of the 1:3
        loop are sharp in these coordinates (on `coarse` the branch turns by ~π/2 over an
        arclength of a few 1e-3).
    max_iterations
        Newton iterations of a corrector before its step is shortened: from a good
        predictor it converges in 2–3, and a step that stalls costs more than a short one.
    tol
        The correctors' relative residual; tighter than a single solve's, so that the
        secants of short steps, whose turns decide the step, are not made of the
        correctors' error.

    Raises
    ------
    BranchStopped
        When no step down to ``min_step`` is accepted (after the points already yielded).
    """
    min_step = 1e-5 * step if min_step is None else min_step
    h = step
    for _ in range(max_points):
        dx, dp, ds = _secant(prev, last)
        p_last, rejected = last.problem.delta_prime, []
        while h >= min_step:
            x_pred, p_pred = last.x + (h / ds) * dx, p_last + (h / ds) * dp
            try:
                orbit = solve_on_branch(last.problem.at(p_pred), x_pred, (dx / ds, dp / p_last / ds),
                                        tol=tol, max_iterations=max_iterations)
            except RuntimeError as exc:
                rejected.append(f"step {h:.4g}: {exc}")
                h /= 4              # a stalled corrector costs more than a short step
                continue
            mx, mp, ms = _secant(last, orbit)
            scale = last.problem.norm(last.x) ** 2
            cos = (mx @ last.problem.mass_times(dx) / scale + mp * dp / p_last ** 2) / (
                ms * ds + 1e-300)
            angle = float(np.arccos(np.clip(cos, -1.0, 1.0)))
            turn = angle * 2 * ms / (ds + ms)   # the branch's turn over this step alone
            if angle > 0.5 * np.pi:             # running back: the corrector left the branch
                rejected.append(f"step {h:.4g}: the secant turned back by {angle:.2f} rad")
                h /= 4
                continue
            if turn > max_turn_rad:        # the turn grows with the step: aim at half the limit
                rejected.append(f"step {h:.4g}: the branch turned by {turn:.2f} rad over it")
                h *= float(np.clip(0.5 * max_turn_rad / turn, 0.1, 0.5))
                continue
            break
        else:
            raise BranchStopped(rejected)
        yield BranchStep(orbit, ms, rejected)
        prev, last = last, orbit
        if not bounds[0] <= orbit.problem.delta_prime <= bounds[1]:
            return
        if not rejected:       # aim at half the largest turn, at most doubling the step
            h = min(step, h * float(np.clip(0.5 * max_turn_rad / max(turn, 1e-12), 1.0, 2.0)))
