"""``chiral-plates map``: the curves and labelled regions of :class:`studies.maps.StateMap`
for the ring or the modal plate, the labels checked at sample points by transients from
several starts in one Dask sweep (the basin machinery), MAP.csv / MAP.png / MAP.json
(docs/maps.md)."""
from __future__ import annotations

import time

import numpy as np

from .maps import StateMap

END_CLASS = {"zero": "decayed", "chiral": "chiral", "chiral loop": "chiral",
             "non-chiral": "non-chiral"}
"""The transient end class (:func:`dynamics.readouts.classify_end_state`) each stable
state settles to (``chiral 3``, … are chiral too)."""

STARTS = ({"initial": "mode1", "initial_amplitude_nm": 0.005},
          {"initial": "mode1", "initial_amplitude_nm": 5.0, "initial_rotation_deg": 45.0},
          {"initial": "random0", "initial_amplitude_nm": 0.5})
"""The modal samples' starts: mode 1 small (the paper's), mode 1 rotated 45° in its pair
and large, a seeded random field of the six lowest modes."""

TRIMER_STARTS = ({"initial": "floquet", "initial_norm": 0.01},
                 {"initial": "random", "initial_norm": 0.3, "seed": 1},
                 {"initial": "random", "initial_norm": 1.0, "seed": 2})
"""The ring's samples' starts: its amplified Floquet mode, two seeded random states."""


class ModalFamilies:
    """(branch, x) → the modal family along δ′ at ``y`` = y0 started at δ′ = x."""

    def __init__(self, args, y: str, y0: float):
        self.mesh, self.modes, self.q_factor = args.mesh, args.modes, args.q_factor
        self.plate, self.y, self.y0 = args.plate, y, y0

    def __call__(self, branch, x):
        from fem.modal import modal_model
        from fem.steady import with_parameter
        from studies.families import modal_family_on

        model = with_parameter(modal_model(self.mesh, x, self.modes, self.q_factor,
                                           plate=self.plate), self.y, self.y0)
        return modal_family_on(model, branch)


class TrimerFamilies:
    """(branch, x) → the ring's family along δ at ``y`` = y0 started at δ = x."""

    def __init__(self, params, y: str, y0: float):
        self.params, self.y, self.y0 = params, y, y0

    def __call__(self, branch, x):
        from reduced.steady import TrimerFamily, non_chiral_start, with_parameter

        p = with_parameter(with_parameter(self.params, self.y, self.y0), "delta-prime", x)
        guess = non_chiral_start(p) if branch == "non-chiral" else None
        return TrimerFamily(p, "delta-prime", branch, guess)


GRID = {"modal": (4, 3), "trimer": (5, 3)}
"""The sample grid (x by y) of each model: a modal transient on ``paper`` costs ~20 s, the
ring's ~1 s."""


def sample_points(x_range, y_range, marks, shape=(5, 3)) -> list[tuple]:
    """A ``shape`` grid (x by y) over the map's interior and the marked points (x, y)
    inside it."""
    (x0, x1), (y0, y1), (nx, ny) = x_range, y_range, shape
    grid = [(x0 + (i + 0.5) * (x1 - x0) / nx, y0 + (j + 0.5) * (y1 - y0) / ny)
            for j in range(ny) for i in range(nx)]
    return grid + [m for m in marks if x0 <= m[0] <= x1 and y0 <= m[1] <= y1]


def starts_of(model: str) -> tuple:
    """The starts of each sample point's transients."""
    return STARTS if model == "modal" else TRIMER_STARTS


def sample_spec(model: str, args, y: str, points, base):
    """The sweep (one case per sample point and start) of the label checks."""
    from sweeps.spec import SweepSpec

    cases = []
    for i, (x, yv) in enumerate(points):
        for start in starts_of(model):
            if model == "modal":
                case = {"delta_prime": x, ("q_factor" if y == "q-factor" else "detuning"): yv}
            else:
                from reduced.steady import with_parameter
                p = with_parameter(with_parameter(base, y, yv), "delta-prime", x)
                case = {"epsilon": p.epsilon, "delta": p.delta, "k": p.k, "alpha": p.alpha,
                        "n": p.n, **({"gamma": p.gamma} if p.gamma is not None else {})}
            cases.append({**case, **start})
    fixed = {"model": "modal", "mesh": args.mesh, "duration_us": args.duration_us} \
        if model == "modal" else {"t_end": args.duration, "window": 200.0}
    if model == "modal" and args.modes:
        fixed["modes"] = args.modes
    if model == "modal" and getattr(args, "device", None):
        fixed["device"] = args.device
    return SweepSpec("simulate" if model == "modal" else "trimer", fixed, cases=cases,
                     source="chiral-plates map")


def check_samples(rows, points, labels, per_point: int) -> list[dict]:
    """Per sample point: its label, the end classes of its transients (``rows`` in the
    order of :func:`sample_spec`'s cases, ``per_point`` to a point), and whether every
    settled one is a state of the label (``agrees``; None where none settled)."""
    def end(row):
        e = row.get("end_state")
        return e.get("state") if isinstance(e, dict) else e
    out = []
    for i, (x, y) in enumerate(points):
        ends = [end(r) for r in rows[i * per_point:(i + 1) * per_point]]
        allowed = {END_CLASS.get(s, "chiral") for s in labels[i]}
        settled = [e for e in ends if e not in (None, "unsettled")]
        out.append({"x": x, "y": y, "label": list(labels[i]), "end_states": ends,
                    "agrees": all(e in allowed for e in settled) if settled else None})
    return out


class Background:
    """``fn(*args, stop=event, **kwargs)`` in a daemon thread: the sample sweep runs while
    the curves are followed (it waits on Dask workers, so it holds no core of its own);
    a map that fails in its curves stops it (:meth:`cancel`) instead of waiting for it."""

    def __init__(self, fn, *args, **kwargs):
        import threading

        self._out, self._stop = {}, threading.Event()

        def run():
            try:
                self._out["value"] = fn(*args, stop=self._stop, **kwargs)
            except BaseException as exc:        # re-raised in the caller's thread
                self._out["error"] = exc
        self._thread = threading.Thread(target=run, daemon=True)
        self._thread.start()

    def result(self):
        """The value, once it is done (its exception re-raised)."""
        self._thread.join()
        if "error" in self._out:
            raise self._out["error"]
        return self._out["value"]

    def cancel(self) -> None:
        """Ask ``fn`` to stop and wait until it has (its value or error dropped)."""
        self._stop.set()
        self._thread.join()


def state_map(family_of, y: str, x_range, y_range, progress=None, resolution=(160, 100)):
    """The map's curves and its labels over a ``resolution`` grid: (StateMap, grid dict)."""
    t0 = time.perf_counter()
    m = StateMap(family_of, y, x_range, y_range, progress)
    m.chiral()
    m.non_chiral()
    xs = np.linspace(*m.x_range, resolution[0])
    ys = np.linspace(*m.y_range, resolution[1])
    labels = [[m.label(x, yv) for x in xs] for yv in ys]
    found = sorted({lab for row in labels for lab in row})
    index = np.array([[found.index(lab) for lab in row] for row in labels])
    regions = []
    for k, lab in enumerate(found):
        iy, ix = np.nonzero(index == k)
        c = np.argmin((ix - ix.mean()) ** 2 + (iy - iy.mean()) ** 2)
        regions.append({"label": " + ".join(lab), "stable_states": list(lab),
                        "area_fraction": float(len(ix) / index.size),
                        "at": [float(xs[ix[c]]), float(ys[iy[c]])]})
    return m, {"x": xs, "y": ys, "index": index, "labels": found, "regions": regions,
               "wall_s": time.perf_counter() - t0}
