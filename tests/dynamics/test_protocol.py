"""The model protocol: the thin models declare it, and the solvers need nothing else."""
import numpy as np
import pytest

from dynamics import SecondOrderModel, first_order_rhs
from dynamics.integrators import InertiaCorrection, Prewarped
from reduced.model import TrimerModel, TrimerParams, trimer_rhs


def test_trimer_model_is_the_trimer_equation():
    p = TrimerParams(epsilon=0.06, delta=0.6, k=1.0)
    m = TrimerModel(p)
    assert isinstance(m, SecondOrderModel)
    z = np.random.default_rng(0).standard_normal(6)
    assert np.allclose(first_order_rhs(m)(0.7, z), trimer_rhs(0.7, z, p), rtol=1e-14)
    x, h = z[:3], 1e-6
    fd = np.column_stack([(m.force(x + h * e, 0.7) - m.force(x - h * e, 0.7)) / (2 * h)
                          for e in np.eye(3)])
    assert np.allclose(m.tangent(x, 0.7), fd, rtol=1e-8, atol=1e-9)


def test_prewarped_model_keeps_forces_and_declares_the_inertia_change():
    m = TrimerModel(TrimerParams())
    corr = InertiaCorrection(np.eye(3)[:, :1], np.array([0.01]))
    pw = Prewarped(m, corr)
    assert isinstance(pw, SecondOrderModel) and pw.inertia_correction is corr
    x = np.array([0.1, -0.2, 0.3])
    assert np.array_equal(pw.force(x, 0.2), m.force(x, 0.2))
    assert pw.mass is m.mass and pw.mass_damping == m.mass_damping


def test_first_order_form_refuses_a_non_identity_mass():
    class Heavy(TrimerModel):
        pass
    m = Heavy(TrimerParams())
    m.mass = 2 * np.eye(3)
    with pytest.raises(ValueError, match="identity mass"):
        first_order_rhs(m)
