"""The branch of any orbit family (:class:`dynamics.orbits.OrbitFamily`) along its
parameter on the one continuation engine (:func:`dynamics.continuation.continue_branch`,
through the family's own :meth:`~dynamics.orbits.OrbitFamily.branch_problem`), read out
point by point: what ``chiral-plates continuation`` draws (docs/steady.md).

A chiral branch that shrinks to the zero state stops there, at the branch point placed by
the parabola p(a) = p* + c a² in the signed size a of the state (past it the branch is
the same motion half a period later)."""
from __future__ import annotations

import time

import numpy as np

from .continuation import ContinuationSettings, continue_branch

CONTINUATION = ContinuationSettings(step=0.04)
"""Steps of at most 0.04 in the arclength of (state / its size at the start, parameter /
the span asked for); the points to 1e-7 of the state (:class:`dynamics.periodic.OrbitBranch`:
their amplitudes to ~1e-7 nm; the chord corrector needs half the iterations of 1e-9)."""


def continuation_between(family, p_from: float, p_to: float,
                         settings=CONTINUATION, progress=None) -> dict:
    """The branch through the family's start, followed to both ``p_from`` and ``p_to``
    (one leg when the start is at an end), as one curve ordered from the ``p_from`` side;
    ``progress`` as in :func:`continuation`."""
    bounds = (min(p_from, p_to), max(p_from, p_to))
    legs = [continuation(family, p, settings, bounds, progress) for p in (p_from, p_to)
            if p != family.value]
    if len(legs) == 1:
        return legs[0] if p_to != family.value else \
            {**legs[0], "rows": legs[0]["rows"][::-1], "states": legs[0]["states"][::-1]}
    down, up = legs
    return {"rows": down["rows"][::-1] + up["rows"][1:],
            "states": down["states"][::-1] + up["states"][1:], "folds": down["folds"] + up["folds"],
            "zero_state_at": down["zero_state_at"] or up["zero_state_at"],
            "bifurcations": down["bifurcations"] + up["bifurcations"],
            "stop_reason": f"{down['stop_reason']}; {up['stop_reason']}",
            "wall_s": down["wall_s"] + up["wall_s"]}


def continuation(family, p_end: float, settings=CONTINUATION, bounds=None,
                 progress=None) -> dict:
    """The branch of an orbit family (:class:`dynamics.orbits.OrbitFamily`) from its start
    towards ``p_end``, read out point by point; ``progress(point)`` with each new
    :class:`dynamics.continuation.BranchPoint` as it is found."""
    t_wall = time.perf_counter()
    p0 = family.value
    lo, hi = bounds if bounds is not None else (min(p0, p_end), max(p0, p_end))
    start = family.start()
    orbits = family.branch_problem(float(np.abs(start).max()), hi - lo)
    z0 = orbits.start(start, p0)
    # the second point a quarter step on at fixed p: the first secant
    p1 = p0 + np.sign(p_end - p0) * 0.25 * settings.step * (hi - lo)
    z1 = orbits.start(z0, p1)
    zero = {}

    def through_zero(u, p, u_prev, p_prev):
        """The chiral branch meets the zero state (it then continues as −u, the same
        motion half a period later): stop, and place the branch point where p(a) =
        p* + c a², a the signed size of the state, passes a = 0."""
        a0, a1 = np.linalg.norm(u_prev), u @ u_prev / np.linalg.norm(u_prev)
        if a1 >= 0:
            return ""
        c = (p_prev - p) / (a0 ** 2 - a1 ** 2)
        zero["parameter"] = float(p_prev - c * a0 ** 2)
        return "the branch reached the zero state"

    branch = continue_branch(orbits, (z0, p0), (z1, p1), (lo, hi), settings,
                             stop=through_zero, progress=progress)
    return _read_out(family, branch, zero, abs(p_end - p0), t_wall)


def continuation_from_threshold(family, p_from: float, p_to: float, settings=CONTINUATION,
                                progress=None) -> dict:
    """The branch born where the zero state turns unstable between ``p_from`` and
    ``p_to`` (:func:`dynamics.fold_curves.threshold`), followed from there across the
    range: branch switching at the threshold, no start below it needed. ``family`` is
    any member whose start exists (above the threshold); its start's size scales the
    first two points, solved on the hyperplanes ⟨v, z⟩ = a (a = 5 % and 10 % of that
    size, v the threshold's null vector), where p − p* ∝ a² is still small. The curve's
    first row is the threshold itself (the zero state, amplitude 0); ``zero_state_at``
    is p*."""
    from .fold_curves import threshold

    t_wall = time.perf_counter()
    lo, hi = min(p_from, p_to), max(p_from, p_to)
    p_star, v, _ = threshold(family, lo, hi)
    size = float(np.abs(family.start()).max())
    orbits = family.branch_problem(size, hi - lo)
    first, second = (orbits.correct(a * size * v, p_star, v, 0.0, orbits.scales(v, p_star))[:2]
                     for a in (0.05, 0.1))
    branch = continue_branch(orbits, first, second, (lo, hi), settings, progress=progress)
    out = _read_out(family, branch, {"parameter": p_star}, hi - lo, t_wall)
    birth = {**out["rows"][0], "parameter": p_star, "max_multiplier_abs": 1.0,
             "amplitude": [0.0] * len(out["rows"][0]["amplitude"])}
    out["rows"].insert(0, birth)
    out["states"].insert(0, np.zeros_like(first[0]))
    return out


def _read_out(family, branch, zero: dict, span: float, t_wall: float) -> dict:
    """The continuation's dict of a followed branch: its rows read out point by point."""
    if zero:
        if branch.stop_reason == "the branch reached the zero state":
            branch.points.pop()        # the point past zero is the same branch again
        # that turn is the branch point, not a fold
        branch.folds = [f for f in branch.folds if abs(f - zero["parameter"]) > 1e-3 * span]
        branch.bifurcations = [b for b in branch.bifurcations  # its multipliers all tend to 1
                               if abs(b["parameter"] - zero["parameter"]) > 1e-3 * span]
    rows = []
    for pt in branch.points:
        member = family.with_parameter(pt.parameter)
        rows.append({"parameter": pt.parameter,
                     "amplitude": list(member.readout(member.orbit_of(pt.u)).amplitude),
                     "stable": pt.stable,
                     "max_multiplier_abs": float(np.abs(pt.spectrum).max())})
    return {"rows": rows, "states": [pt.u for pt in branch.points], "folds": branch.folds,
            "zero_state_at": zero.get("parameter"),
            "bifurcations": [
        {"parameter": b["parameter"], "crossing_abs": float(abs(b["crossing"])),
         "crossing_angle_rad": float(np.angle(b["crossing"]))} for b in branch.bifurcations],
        "stop_reason": branch.stop_reason, "wall_s": time.perf_counter() - t_wall}
