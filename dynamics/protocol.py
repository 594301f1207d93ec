"""The model interface: M ẍ + C ẋ + f(x, t) = 0, declared once.

Every solver in :mod:`dynamics` (time integrators, and the periodic-orbit and
continuation layer) is written against :class:`SecondOrderModel` and nothing else;
the full von Kármán plate, its modal model and the discrete trimer are thin classes
that expose it (pyMOR's interface-plus-thin-models).

Attributes a model declares (``None`` where it has nothing to say):

* ``mass``, ``damping``: constant (n, n) matrices, sparse or dense;
* ``mass_damping``: a with C = a M, which lets a solver form M a + C v with one product;
* ``norm_weights``: weights of the kinetic norm Newton measures updates in (diag M for
  a plate: it weighs the physical, low modes and not the stiff, numerically damped ones);
* ``inertia_correction``: the low-rank change M' − M of a prewarped model
  (:mod:`dynamics.integrators.prewarp`), applied to accelerations only.
"""
from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class SecondOrderModel(Protocol):
    """M ẍ + C ẋ + f(x, t) = 0 with constant M and C (see the module docstring)."""

    mass: object
    damping: object
    mass_damping: float | None
    norm_weights: np.ndarray
    inertia_correction: object | None

    def force(self, x: np.ndarray, t: float) -> np.ndarray:
        """Internal force f(x, t)."""

    def tangent(self, x: np.ndarray, t: float):
        """∂f/∂x at (x, t), or an approximation good enough for a Newton matrix."""


def as_dense(a) -> np.ndarray:
    """A model's matrix (sparse or dense) as a dense float array."""
    return np.asarray(a.toarray() if hasattr(a, "toarray") else a, dtype=float)


def identity_mass(model: SecondOrderModel) -> bool:
    """Whether the model's mass matrix is the identity (modal and discrete models)."""
    m = as_dense(model.mass)
    return m.shape[0] == m.shape[1] and np.array_equal(m, np.eye(m.shape[0]))


def first_order_rhs(model: SecondOrderModel):
    """ż = F(t, z) for z = (x, v) of a model with M = I: F = (v, −C v − f(x, t)).

    For the explicit (Runge–Kutta) integration of small models; a plate is stepped
    by the implicit integrators instead.
    """
    if not identity_mass(model):
        raise ValueError("first_order_rhs needs a model with identity mass")
    n = model.mass.shape[0]
    damping = model.damping

    def rhs(t, z):
        x, v = z[:n], z[n:]
        return np.concatenate([v, -(damping @ v) - model.force(x, t)])
    return rhs
