"""Polyline geometry of branches in the relative (parameter, amplitude) plane: the
distance of a point from a curve and arclength (the folds of a sampled branch:
:func:`dynamics.continuation.folds`)."""
from __future__ import annotations

import numpy as np


def nearest_on_curve(point, curve) -> tuple[float, int]:
    """(distance, index of the nearest vertex of the nearest segment) of (δ′, A) from the
    polyline ``curve``, in the plane of relative changes (see :func:`curve_distance`)."""
    p = np.asarray(point, float)
    c = np.asarray(curve, float) / p
    a, b = c[:-1], c[1:]
    d = b - a
    s = np.clip(np.einsum("ij,ij->i", 1.0 - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300),
                0.0, 1.0)
    dist = np.linalg.norm(a + s[:, None] * d - 1.0, axis=1)
    k = int(np.argmin(dist))
    return float(dist[k]), k + int(s[k] > 0.5)


def curve_distance(point, curve) -> float:
    """Distance of (δ′, A) from the polyline ``curve`` (rows of (δ′, A)) in the plane of
    relative changes (δ′ and A each divided by the point's own): at a fold, where A at a
    fixed δ′ is ill-conditioned, this still measures how far two branches lie apart."""
    return nearest_on_curve(point, curve)[0]


def arclength(points) -> np.ndarray:
    """Arclength along consecutive (δ′, A) points in the plane of relative changes."""
    c = np.asarray(points, float)
    return np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(c, axis=0) / c[1:], axis=1))]
