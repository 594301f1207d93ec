"""Two-parameter curves of any shooting family (:class:`dynamics.orbits.ShootingFamily`,
the ring of any N and the modal plate): the folds of its orbits and the zero state's
threshold, followed in a second parameter on the one continuation engine through
:class:`dynamics.folds.FoldCurve` (minimally augmented); and the threshold along the
family's own parameter, where a branch is born (:func:`threshold`)."""
from __future__ import annotations

import time

import numpy as np

from .continuation import ContinuationSettings, continue_branch
from .folds import FoldCurve, TorusCurve
from .periodic import shoot

CURVE = ContinuationSettings(step=0.05, max_points=300)
"""Steps of at most 0.05 in the arclength of (fold state / its size, p / its span,
q / its span): ~40 points across a curve that spans the map once."""


def problems(family, second: str):
    """(p, q) → the shooting problem of ``family`` at its own parameter p and ``second``
    at q."""
    return lambda p, q: family.with_values({second: q}).with_parameter(p).problem()


def _curve(family, second, u0, q_range, p_range, kind, settings, progress) -> dict:
    """The curve through u0 at the family's own value of ``second``, followed to both
    ends of ``q_range`` (one leg where it starts at an end); a leg stops where p leaves
    ``p_range``."""
    t_wall = time.perf_counter()
    q0 = family.value_of(second)
    (q_lo, q_hi), (p_lo, p_hi) = sorted(q_range), sorted(p_range)
    n = 2 * family.problem().n
    z_scale = 1.0 if kind == "threshold" else float(np.abs(u0[:-1]).max())
    scales = (z_scale, p_hi - p_lo, q_hi - q_lo)
    problem = TorusCurve(problems(family, second), scales, n) if kind == "torus" else \
        FoldCurve(problems(family, second), scales, n, kind == "threshold")
    first = problem.start(u0, q0)
    borders, pair = problem.borders, getattr(problem, "pair", None)

    def outside(u, q, *_):
        return "left the range of the first parameter" if not p_lo <= u[-1] <= p_hi else ""
    legs = []
    for end in [e for e in (q_lo, q_hi) if e != q0]:
        problem.borders = borders
        if kind == "torus":
            problem.pair = pair
        q1 = q0 + np.sign(end - q0) * 0.25 * settings.step * (q_hi - q_lo)
        second_point = problem.correct(first, q1, np.zeros_like(first), 1.0, (1.0, problem.sq))[0]
        legs.append(continue_branch(problem, (first, q0), (second_point, q1), (q_lo, q_hi),
                                    settings, stop=outside, progress=progress))
    # from the q_lo side: the leg towards q_lo reversed, then the one towards q_hi
    found = legs[0].points if q0 == q_lo else \
        legs[0].points[::-1] + [pt for leg in legs[1:] for pt in leg.points[1:]]
    return {"points": [[float(pt.u[-1]), float(pt.parameter)] for pt in found],
            "start": 0 if q0 == q_lo else len(legs[0].points) - 1,
            "states": [pt.u[:-1] for pt in found],
            "stop_reason": "; ".join(leg.stop_reason for leg in legs),
            "wall_s": time.perf_counter() - t_wall}


def fold_curve(family, second: str, state, p: float, q_range, p_range,
               settings: ContinuationSettings = CURVE, progress=None) -> dict:
    """The fold of ``family``'s orbits near (``state``, p) (a point of a one-parameter
    branch beside its fold), located at the family's own value of ``second`` and followed
    in ``second`` across ``q_range`` while p stays in ``p_range``.

    Returns
    -------
    dict
        ``points``: [p, q] along the curve, from the q_lo side; ``start``: the index of
        the point located at the family's own q; ``states``: the fold's
        orbit state z at each (empty on the threshold); ``stop_reason`` of each leg;
        ``wall_s``.
    """
    return _curve(family, second, np.r_[np.asarray(state, float), p], q_range, p_range,
                  "fold", settings, progress)


def torus_curve(family, second: str, state, p: float, q_range, p_range,
                settings: ContinuationSettings = CURVE, progress=None) -> dict:
    """The Neimark–Sacker point of ``family``'s orbits near (``state``, p) (a branch point
    beside a complex pair's crossing of the unit circle), located at the family's own
    value of ``second`` and followed in it (:class:`dynamics.folds.TorusCurve`):
    :func:`fold_curve`'s dict."""
    return _curve(family, second, np.r_[np.asarray(state, float), p], q_range, p_range,
                  "torus", settings, progress)


def threshold_curve(family, second: str, p: float, q_range, p_range,
                    settings: ContinuationSettings = CURVE, progress=None) -> dict:
    """The zero state's threshold (the tongue's edge) near p, followed in ``second``:
    :func:`fold_curve`'s dict."""
    return _curve(family, second, np.r_[float(p)], q_range, p_range, "threshold", settings,
                  progress)


def threshold(family, lo: float, hi: float, xtol: float = 1e-12) -> tuple:
    """(p*, v, stable_below): where between ``lo`` and ``hi`` the zero state of
    ``family``'s (symmetry-reduced) map turns unstable, by bisection of its largest
    multiplier's modulus, the real null vector v (|v| = 1) of the branch born there, and
    whether the zero state is the stable one below p*. ValueError
    where the zero state's stability does not change between lo and hi, or changes by
    a multiplier other than +1 (no orbit of this symmetry is born there)."""
    from scipy.optimize import brentq

    problem = family.with_parameter(lo).problem()
    zero = np.zeros(2 * problem.n)

    def multipliers(p):
        jac = shoot(family.with_parameter(p).problem(), zero, True)[1]
        return np.linalg.eig(jac + np.eye(len(zero)))

    def growth(p):
        return float(np.log(np.abs(multipliers(p)[0]).max()))
    g_lo, g_hi = growth(lo), growth(hi)
    if g_lo * g_hi > 0:
        raise ValueError(f"the zero state is {'un' * (g_lo > 0)}stable from {family.parameter} "
                         f"= {lo:.6g} to {hi:.6g}: no branch is born between them")
    p_star = brentq(growth, lo, hi, xtol=xtol, rtol=4 * np.finfo(float).eps)
    mu, vecs = multipliers(p_star)
    k = int(np.argmax(np.abs(mu)))
    if abs(mu[k] - 1) > 1e-6:
        raise ValueError(f"the zero state turns unstable at {family.parameter} = {p_star:.6g} "
                         f"by the multiplier {mu[k]:.4g}, not +1: no orbit of this symmetry "
                         "is born there")
    v = np.real(vecs[:, k])
    return float(p_star), v / np.linalg.norm(v), bool(g_lo < 0)
