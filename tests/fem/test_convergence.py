"""Observed order and Richardson extrapolation on sequences with a known limit."""
import numpy as np
import pytest

from fem.convergence import observed_order, richardson, scaled_spec
from meshes import PRESETS


@pytest.mark.parametrize("p", [2.0, 4.0, 6.3])
def test_order_and_limit_of_an_exact_power_law(p):
    limit, c, ratio = 52.1245, 3.7, 1.414
    h = np.array([1.0, 1 / ratio, 1 / ratio ** 2])
    f = limit + c * h ** p
    q = observed_order(*f, ratio)
    assert q == pytest.approx(p, rel=1e-9)
    assert richardson(f[1], f[2], ratio, q) == pytest.approx(limit, rel=1e-12)


def test_non_monotone_sequences_have_no_order():
    assert np.isnan(observed_order(1.0, 1.1, 1.05, 2.0))
    assert richardson(1.0, 1.05, 2.0, float("nan")) == 1.05   # no extrapolation without an order


def test_scaled_spec_scales_every_size_and_keeps_the_grading_shape():
    base = PRESETS["paper"]
    s = scaled_spec(base, 0.5)
    for name in ("h_bulk_um", "h_edge_um", "h_corner_um"):
        assert getattr(s, name) == pytest.approx(0.5 * getattr(base, name))
    assert s.edge_slope == base.edge_slope and s.geometry == base.geometry
