"""Pseudo-arclength continuation of a steady-state branch in one parameter p: the one
engine every model's branch problem plugs into (:class:`BranchProblem`): the shooting
map of the trimer's and the modal model's orbits (:class:`dynamics.periodic.OrbitBranch`)
and the full plate's harmonic balance (:class:`fem.harmonic_continuation.HarmonicBranch`).

A secant predictor from the last two points, the problem's corrector on the hyperplane
through the predicted point normal to that secant, which stays well posed where the
branch turns back in p (a fold). Steps and turns are measured in the problem's scaled
coordinates (Δu/s_u, Δp/s_p, :meth:`BranchProblem.scales`). A step is accepted when its
corrector converges and the branch turns by less than ``max_turn_rad`` over it;
otherwise it is shortened (to a quarter when the corrector fails; towards half the
largest turn when it turned too far). After an accepted step it grows towards a turn of
half the largest (at most doubling). The step that would pass an end of the parameter
range is shortened to land on it, and corrected at that fixed p (AUTO's ``UZSTOP``): a
branch asked for on [p_min, p_max] ends at p_max, not at the first point past it.

The turn over a step is the angle θ between the last secant (length s₀) and the new one
(length s), scaled to the new step: θ·2s/(s₀ + s), the curvature 2θ/(s₀ + s) times s.
θ itself does not vanish as s → 0: a secant is a chord, and the angle between a long last
chord and the tangent at its end is the branch's turn over half that chord. Limiting θ
instead stopped the `coarse` plate's run 0.05 → 0.25 at the sharp upper fold of the 1:3
loop (every step down to 3.5e-6 rejected for an angle of 0.34 rad).

A fold is where p turns back along the points: the vertex of the parabola p(s) through
the three points around the turn (:func:`folds`); a bifurcation where the stability
changes, with the multiplier (or eigenvalue) that crossed.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np


class BranchProblem(Protocol):
    """What the engine needs of a branch: a corrector, the scales of its coordinates,
    the state's inner product, (optionally) the stability of a point, and a solve at
    fixed p for the first points."""

    def correct(self, u: np.ndarray, p: float, du: np.ndarray, dp: float, scales) -> tuple:
        """(u, p, iterations) of the branch point on the hyperplane through the predicted
        (u, p) normal to the unit secant (du, dp) of the scaled coordinates
        (Δu/s_u, Δp/s_p, ``scales`` = (s_u, s_p) of the last point):
        ⟨du, u′ − u⟩/s_u + dp (p′ − p)/s_p = 0. RuntimeError where it fails."""

    def scales(self, u: np.ndarray, p: float) -> tuple[float, float]:
        """(s_u, s_p): the lengths that scale the state and the parameter at (u, p)."""

    def inner(self, a: np.ndarray, b: np.ndarray) -> float:
        """The state's inner product (Euclidean, or a plate's kinetic ⟨a, M b⟩)."""

    def stability(self, u: np.ndarray, p: float) -> tuple:
        """(stable, spectrum) of the point, or (None, None) where not computed."""

    def start(self, u: np.ndarray, p: float) -> np.ndarray:
        """The converged state at the fixed parameter p from ``u``: a branch's first
        points (:func:`dynamics.orbit_branches.continuation`)."""


@dataclass
class BranchPoint:
    """One converged point: its parameter and state, its stability and spectrum (Floquet
    multipliers or eigenvalues, None where not computed), the corrector's iterations,
    its scaled distance from the last point and the steps rejected before it (one line
    each)."""

    parameter: float
    u: np.ndarray
    stable: bool | None
    spectrum: np.ndarray | None
    iterations: int = 0
    step: float = 0.0
    rejected: list = field(default_factory=list)


@dataclass
class Branch:
    """The points of a branch in the order they were found, and what happened on it."""

    points: list = field(default_factory=list)
    folds: list = field(default_factory=list)          # parameter values
    bifurcations: list = field(default_factory=list)   # {"parameter", "crossing"}
    stop_reason: str = ""
    stuck: bool = False         # no step down to min_step was accepted

    @property
    def parameters(self) -> np.ndarray:
        """p of every point."""
        return np.array([p.parameter for p in self.points])


@dataclass(frozen=True)
class ContinuationSettings:
    """Steps (scaled arclength) and limits of :func:`continue_branch`.

    ``step`` is the largest step; ``min_step`` (default step·1e-5) where the engine gives
    up (the folds of the plate's 1:3 loop turn by ~π/2 over a few 1e-3); ``max_turn_rad``
    the largest turn of the branch over one step; ``max_points`` points at most.
    """

    step: float = 0.03
    min_step: float | None = None
    max_turn_rad: float = 0.3
    max_points: int = 400


def _secant(problem, a, b) -> tuple[np.ndarray, float, float]:
    """(Δu, Δp, scaled length) from point a to point b ((u, p) pairs), scaled at b."""
    du, dp = b[0] - a[0], b[1] - a[1]
    su, sp = problem.scales(*b)
    return du, dp, float(np.sqrt(problem.inner(du, du) / su ** 2 + (dp / sp) ** 2))


def _turn(problem, last, direction, new) -> tuple[float, float, float]:
    """(angle, turn over the new step, its length) of the secant last → new against
    ``direction`` = (Δu, Δp, length) of the secant before it."""
    dx, dp, ds = direction
    mx, mp, ms = _secant(problem, last, new)
    su, sp = problem.scales(*last)
    cos = (problem.inner(mx, dx) / su ** 2 + mp * dp / sp ** 2) / (ms * ds + 1e-300)
    angle = float(np.arccos(np.clip(cos, -1.0, 1.0)))
    return angle, angle * 2 * ms / (ds + ms), ms


def _step(problem, prev, last, h: float, s: ContinuationSettings, min_step: float, bounds):
    """(new point, its step, the turn, the rejected steps, whether it landed on a bound) or
    (None, h, 0, rejected, False). A predictor that would leave ``bounds`` is shortened to
    the bound it crosses and corrected at that fixed p (the direction (0, 1)); where that
    fails (a fold just before the bound) the shorter steps after it are ordinary ones."""
    dx, dp, ds = _secant(problem, prev, last)
    su, sp = problem.scales(*last)
    rejected = []
    while h >= min_step:
        u_pred, p_pred = last[0] + (h / ds) * dx, last[1] + (h / ds) * dp
        end = _crossed(bounds, last[1], p_pred)
        if end is None:
            direction = (dx / (ds * su), dp / (ds * sp))
        else:
            u_pred = last[0] + (end - last[1]) / dp * dx
            p_pred, direction = end, (np.zeros_like(dx), 1.0)
        try:
            u, p, its = problem.correct(u_pred, p_pred, *direction, (su, sp))
        except (RuntimeError, FloatingPointError, np.linalg.LinAlgError) as exc:
            rejected.append(f"step {h:.4g}: {exc}")
            h /= 4              # a stalled corrector costs more than a short step
            continue
        landed = end is not None and abs(p - end) <= 1e-9 * (bounds[1] - bounds[0])
        p = end if landed else p    # the fixed-p corrector's round-off in p
        angle, turn, ms = _turn(problem, last, (dx, dp, ds), (u, p))
        if angle > 0.5 * np.pi:             # running back: the corrector left the branch
            rejected.append(f"step {h:.4g}: the secant turned back by {angle:.2f} rad")
            h /= 4
            continue
        if turn > s.max_turn_rad:      # the turn grows with the step: aim at half the limit
            rejected.append(f"step {h:.4g}: the branch turned by {turn:.2f} rad over it")
            h *= float(np.clip(0.5 * s.max_turn_rad / turn, 0.1, 0.5))
            continue
        return (u, p, its), ms, turn, rejected, landed
    return None, h, 0.0, rejected, False


def _crossed(bounds, p: float, p_pred: float):
    """The bound that the step from p (inside ``bounds``) to p_pred passes, or None."""
    lo, hi = bounds
    if p_pred > hi > p:
        return hi
    if p_pred < lo < p:
        return lo
    return None


def continue_branch(problem: BranchProblem, first, second, bounds,
                    settings: ContinuationSettings = ContinuationSettings(), stop=None,
                    progress=None) -> Branch:
    """Follow the branch through the converged points ``first`` and ``second`` ((u, p),
    a short way apart), in the direction from the first to the second, until it reaches
    an end of ``bounds`` = (p_min, p_max) (the step that would pass it is shortened to
    land on it: the last point is at that end), ``max_points`` are found, no step down
    to ``min_step`` is accepted, or ``stop(u, p, u_prev, p_prev)`` returns a reason
    (non-empty). A point outside the bounds (a start point there, or a landing that
    failed where a fold is just before the end) ends the branch too, and is kept.
    ``progress(point)`` is called with every new :class:`BranchPoint` as it is found
    (not the two given; a long run can write its points as it goes).
    """
    s = settings
    min_step = 1e-5 * s.step if s.min_step is None else s.min_step
    branch, h = Branch(), s.step
    for u, p in (first, second):
        _record(branch, problem, np.asarray(u, float), float(p), 0, 0.0, [], None)
    lo, hi = bounds
    span = max(hi - lo, 1e-300)
    while len(branch.points) < s.max_points:
        if not lo - 1e-12 * span <= branch.points[-1].parameter <= hi + 1e-12 * span:
            branch.stop_reason = "left the parameter range"
            break
        prev, last = ((q.u, q.parameter) for q in branch.points[-2:])
        new, ms, turn, rejected, landed = _step(problem, prev, last, h, s, min_step, bounds)
        if new is None:
            branch.stop_reason = rejected[-1] if rejected else "no step accepted"
            branch.stuck = True
            break
        _record(branch, problem, new[0], new[1], new[2], ms, rejected, progress)
        why = stop(new[0], new[1], *last) if stop else ""
        why = why or ("reached the end of the parameter range" if landed else "")
        if why:
            branch.stop_reason = why
            break
        h = ms
        if not rejected:       # aim at half the largest turn, at most doubling the step
            h = min(s.step, h * float(np.clip(0.5 * s.max_turn_rad / max(turn, 1e-12), 1.0, 2.0)))
    else:
        branch.stop_reason = "max_points"
    arc = np.r_[0.0, np.cumsum([q.step for q in branch.points[1:]])]
    branch.folds = folds(branch.parameters, arc)
    return branch


def turns(parameters) -> list[int]:
    """Indices of the points where p turns back (the point beside each fold)."""
    p = np.asarray(parameters, float)
    return [k for k in range(1, len(p) - 1) if (p[k] - p[k - 1]) * (p[k + 1] - p[k]) < 0]


def folds(parameters, arclength) -> list[float]:
    """The folds of a branch sampled at ``parameters`` along ``arclength``: where p turns
    back (:func:`turns`), the vertex of the parabola p(s) through the three points around
    the turn."""
    p, s = np.asarray(parameters, float), np.asarray(arclength, float)
    out = []
    for k in turns(p):
        c = np.polyfit(s[k - 1:k + 2] - s[k], p[k - 1:k + 2], 2)
        out.append(float(np.polyval(c, np.clip(-c[1] / (2 * c[0]), s[k - 1] - s[k],
                                                s[k + 1] - s[k]))))
    return out


def _record(branch, problem, u, p, its, step, rejected, progress) -> None:
    stable, spectrum = problem.stability(u, p)
    last = branch.points[-1] if branch.points else None
    if last is not None and stable is not None and last.stable is not None \
            and stable != last.stable:
        # the multiplier that crossed: the largest on the unstable side of the change
        unstable = last.spectrum if stable else spectrum
        crossing = unstable[np.argmax(np.abs(unstable))] if unstable is not None else None
        branch.bifurcations.append({"parameter": float(0.5 * (p + last.parameter)),
                                    "crossing": crossing})
    branch.points.append(BranchPoint(float(p), u, stable, spectrum, int(its), float(step),
                                     list(rejected)))
    if progress:
        progress(branch.points[-1])
