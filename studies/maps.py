"""Two-parameter maps of a shooting family (the ring, the modal plate): the threshold, the
folds of the chiral branch and the fold of the non-chiral branch, each found on the
one-parameter branch at the map's reference y and followed in y
(:mod:`dynamics.fold_curves`), and the regions between them labelled by their set of
stable states; the workflow behind ``chiral-plates map`` (docs/maps.md).

A region's label is read off the branches at the reference y and carried along the
curves: each stable stretch of a branch there is bounded by the threshold, a fold or the
map's edge, and at another y it spans the x between the same curves. The chiral
branch's stable stretches are named in order from its birth: ``chiral``, then ``chiral
loop`` (beyond the 1:3 loop, docs/steady.md), ``chiral 3``, …; where the two folds
between two stretches have met (a fold curve that ends inside the map: a cusp) the loop
is gone and the two stretches are one. The non-chiral branch gives ``non-chiral``; on
the stable side of the threshold the zero state, ``zero``. A stretch that ends where a
complex pair of multipliers leaves the unit circle (Neimark–Sacker) is bounded by that
point's torus curve (``torus_1``, …); one that ends at a real crossing that is no fold
keeps that end's x at every y, and the map says so (``unfollowed``).
"""
from __future__ import annotations

import numpy as np

from dynamics.continuation import turns
from dynamics.fold_curves import fold_curve, threshold, threshold_curve, torus_curve
from dynamics.orbit_branches import (continuation, continuation_between,
                                     continuation_from_threshold)
from dynamics.orbits import NoStart


def stretches(rows, events: dict) -> list[dict]:
    """The stable stretches of a branch (its ``rows`` in arclength order) with what bounds
    each end: the name of the event (``events``: row index → curve name) within two rows
    of it, None at the branch's own first or last row (the map's edge), else the x of a
    stability change that is no fold (``{"bifurcation": x}``)."""
    runs, k, n = [], 0, len(rows)
    while k < n:
        if rows[k]["stable"]:
            a = k
            while k + 1 < n and rows[k + 1]["stable"]:
                k += 1
            runs.append((a, k))
        k += 1

    def bound(i, end):
        near = [m for m in events if abs(m - i) <= 2]
        if near:
            return events[min(near, key=lambda m: abs(m - i))]
        return None if i == end else {"bifurcation": rows[i]["parameter"]}
    return [{"from": bound(a, 0), "to": bound(b, n - 1),
             "x": [rows[a]["parameter"], rows[b]["parameter"]]} for a, b in runs]


def _piece(ys, start: int) -> tuple[int, int]:
    """The stretch of points around ``start`` along which y runs one way (a curve that
    turns back in y, like the torus curve whose two ends meet at a Q below which the
    window is closed, is two functions x(y), one each side of its turn)."""
    n = len(ys)
    if n < 2:
        return 0, n - 1
    sign = np.sign(ys[min(start + 1, n - 1)] - ys[start] if start + 1 < n else ys[start] - ys[start - 1])
    a, b = start, start
    while a > 0 and np.sign(ys[a] - ys[a - 1]) == sign:
        a -= 1
    while b < n - 1 and np.sign(ys[b + 1] - ys[b]) == sign:
        b += 1
    return a, b


def curve_at(points, y: float, x_range, start: int | None = None) -> float:
    """x of a curve ([x, y] points) at ``y``, linear between its points, on the piece of it
    that runs one way in y through its ``start`` point (the whole curve when None); the
    nearer x edge where that piece left the map through it; NaN where it ends inside the
    map before y (a cusp, or a turn in y: the state it bounds is gone there)."""
    pts = np.asarray(points, float)
    xs, ys = pts[:, 0], pts[:, 1]
    a, b = (0, len(ys) - 1) if start is None else _piece(ys, int(start))
    for i in range(a, b):
        if min(ys[i], ys[i + 1]) <= y <= max(ys[i], ys[i + 1]) and ys[i] != ys[i + 1]:
            return float(xs[i] + (y - ys[i]) * (xs[i + 1] - xs[i]) / (ys[i + 1] - ys[i]))
    lo, hi = x_range
    k = a if abs(y - ys[a]) < abs(y - ys[b]) else b
    if k not in (0, len(ys) - 1):
        return float("nan")                  # the piece ends at a turn in y
    tol = 1e-3 * (hi - lo)
    return float(lo if xs[k] - lo < tol else hi if hi - xs[k] < tol else np.nan)


class StateMap:
    """The curves of a map, the stable stretches they bound, and the label of any point.

    Parameters
    ----------
    family_of
        (branch, x) → the family along x at the reference y, started at x
        (:class:`dynamics.orbits.NoStart` where there is no such state).
    y
        The second parameter (one of :data:`dynamics.orbits.PARAMETERS`).
    x_range, y_range
        The map's extent.
    progress
        ``progress(text)`` as each branch and curve is done.
    """

    def __init__(self, family_of, y: str, x_range, y_range, progress=None):
        self.family_of, self.y = family_of, y
        self.x_range, self.y_range = tuple(sorted(x_range)), tuple(sorted(y_range))
        self.progress = progress or (lambda text: None)
        self.curves, self.stretches, self.missing, self.branches = {}, {}, {}, {}
        self.zero_below = True        # the zero state is stable at x below the threshold

    def _fold(self, family, branch, k, name, events, follow=fold_curve) -> None:
        row = branch["rows"][k]
        self.curves[name] = follow(family, self.y, branch["states"][k], row["parameter"],
                                   self.y_range, self.x_range)
        events[k] = name
        self.progress(f"{name}: {len(self.curves[name]['points'])} points")

    def _tori(self, family, branch, ks, events) -> None:
        """Follow each stability change of ``branch`` by a complex pair (a Neimark–Sacker
        point, not beside a fold at ``ks``) as a torus curve: ``torus_1``, …"""
        rows, found = branch["rows"], 0
        for k in range(1, len(rows)):
            if rows[k]["stable"] == rows[k - 1]["stable"] or any(abs(k - t) <= 2 for t in ks):
                continue
            mid = 0.5 * (rows[k]["parameter"] + rows[k - 1]["parameter"])
            crossing = min(branch["bifurcations"], key=lambda b: abs(b["parameter"] - mid),
                           default=None)
            if crossing is None or abs(crossing["crossing_angle_rad"]) < 1e-6:
                continue                # a real crossing that is no fold: left unfollowed
            found += 1
            side = k if rows[k]["stable"] else k - 1       # a start on the stable side
            name = f"torus_{found}"
            if not self._on_torus(branch, side, name, events):
                self._fold(family, branch, side, name, events, torus_curve)

    def _on_torus(self, branch, k, name, events) -> bool:
        """Whether the torus point beside row k lies on a torus curve already followed
        (the two ends of a window are often one curve that turns in y): then that curve,
        on its other piece through the reference y, is this one too."""
        x = branch["rows"][k]["parameter"]
        span = self.x_range[1] - self.x_range[0]
        for other, c in list(self.curves.items()):
            if not other.startswith("torus"):
                continue
            pts = np.asarray(c["points"])
            y0 = pts[c["start"], 1]
            own = range(*(lambda a, b: (a, b + 1))(*_piece(pts[:, 1], c["start"])))
            for i in range(len(pts) - 1):
                y1, y2 = pts[i, 1], pts[i + 1, 1]
                if i in own or not min(y1, y2) <= y0 <= max(y1, y2) or y1 == y2:
                    continue
                xi = pts[i, 0] + (y0 - y1) * (pts[i + 1, 0] - pts[i, 0]) / (y2 - y1)
                if abs(xi - x) < 0.05 * span:
                    self.curves[name] = {**c, "start": i}
                    events[k] = name
                    self.progress(f"{name}: on {other}'s curve")
                    return True
        return False

    def chiral(self) -> None:
        """The threshold, the chiral branch at the reference y, and its fold curves."""
        lo, hi = self.x_range
        try:
            family = self.family_of("chiral", hi)
            family.start()
        except NoStart as exc:
            self.missing["chiral"] = f"none at the map's high x: {exc}"
            return
        try:
            born, _, self.zero_below = threshold(family, lo, hi)
        except ValueError as exc:
            born, self.missing["threshold"] = None, str(exc)
        branch = continuation_from_threshold(family, lo, hi) if born is not None else \
            continuation(family, lo)
        self.branches["chiral"] = branch
        self.progress(f"chiral branch: {len(branch['rows'])} points, folds "
                      f"{[round(f, 5) for f in branch['folds']]}")
        events = {}
        if born is not None:
            events[0] = "threshold"
            self.curves["threshold"] = threshold_curve(family, self.y, born, self.y_range,
                                                       self.x_range)
            self.progress(f"threshold: {len(self.curves['threshold']['points'])} points")
        ks = turns([r["parameter"] for r in branch["rows"]])
        xs = [branch["rows"][k]["parameter"] for k in ks]
        names = [("loop_upper_fold" if x == max(xs) else "loop_lower_fold") for x in xs] \
            if len(ks) == 2 else [f"chiral_fold_{i + 1}" for i in range(len(ks))]
        for k, name in zip(ks, names):
            self._fold(family, branch, k, name, events)
        self._tori(family, branch, ks, events)
        self.stretches["chiral"] = stretches(branch["rows"], events)

    def non_chiral(self) -> None:
        """The non-chiral branch from a transient at the map's high x (or at 3/4 or half
        of its range, where the one at the high x ends elsewhere), followed across the
        range through its fold, and that fold's curve."""
        lo, hi = self.x_range
        family, tried = None, []
        for x in (hi, lo + 0.75 * (hi - lo), lo + 0.5 * (hi - lo)):
            try:
                family = self.family_of("non-chiral", x)
                family.start()
                break
            except NoStart as exc:
                tried.append(f"at x = {x:.4g}: {exc}")
        if family is None:
            self.missing["non-chiral"] = "; ".join(tried)
            return
        branch = continuation_between(family, lo, hi)
        self.branches["non-chiral"] = branch
        self.progress(f"non-chiral branch: {len(branch['rows'])} points, folds "
                      f"{[round(f, 5) for f in branch['folds']]}")
        events = {}
        ks = turns([r["parameter"] for r in branch["rows"]])
        if ks:
            self._fold(family, branch, ks[0], "non_chiral_fold", events)
        self.stretches["non-chiral"] = stretches(branch["rows"], events)

    def _end(self, bound, fallback: float, y: float) -> float:
        """x of a stretch's end at y: its curve there, the edge it started at, or a fixed
        bifurcation x."""
        if bound is None:
            return min(self.x_range, key=lambda e: abs(e - fallback))
        if isinstance(bound, dict):
            return bound["bifurcation"]
        c = self.curves[bound]
        return curve_at(c["points"], y, self.x_range, c.get("start"))

    def spans(self, branch: str, y: float) -> list[tuple]:
        """(name, x_a, x_b) of each stable stretch of ``branch`` at y; stretches whose
        bounding folds have met (NaN) merged, under the first one's name."""
        out = []
        for i, s in enumerate(self.stretches.get(branch, [])):
            a, b = self._end(s["from"], s["x"][0], y), self._end(s["to"], s["x"][1], y)
            if out and np.isnan(out[-1][2]) and np.isnan(a):      # the loop has closed
                out[-1] = (out[-1][0], out[-1][1], b)
                continue
            if not out and np.isnan(a) and "threshold" in self.curves:
                # the fold of a branch born subcritically ended on the threshold (the
                # tongue's tip): past it the branch is born there supercritically
                a = self._end("threshold", a, y)
            out.append((self._name(branch, i), a, b))
        return out

    def _name(self, branch: str, i: int) -> str:
        """The state of stable stretch i, by the folds the branch turned at before it:
        a chiral stretch after none is ``chiral``, after the loop's two ``chiral loop``."""
        if branch != "chiral":
            return branch
        ss = self.stretches[branch]

        def folds_before(k):
            bounds = [b for s in ss[:k] for b in (s["from"], s["to"])] + [ss[k]["from"]]
            return len({b for b in bounds if isinstance(b, str) and "fold" in b})
        extra = folds_before(i) - folds_before(0)    # a subcritical birth's fold comes first
        return {0: "chiral", 2: "chiral loop"}.get(extra, f"chiral after {extra} folds")

    def label(self, x: float, y: float) -> tuple[str, ...]:
        """The stable states at (x, y), sorted."""
        states = set()
        if "threshold" in self.curves:
            t = self._end("threshold", x, y)
            if np.isfinite(t) and (x < t) == self.zero_below:
                states.add("zero")
        for branch in self.stretches:
            for name, a, b in self.spans(branch, y):
                if np.isfinite(a) and np.isfinite(b) and min(a, b) <= x <= max(a, b):
                    states.add(name)
        return tuple(sorted(states)) or ("no stable periodic state",)

    def unfollowed(self) -> list[float]:
        """x at the reference y of the stability changes that bound a stretch and are no
        fold (kept fixed in y)."""
        return [b["bifurcation"] for ss in self.stretches.values() for s in ss
                for b in (s["from"], s["to"]) if isinstance(b, dict)]
