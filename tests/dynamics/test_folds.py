"""Folds in two parameters (minimally augmented), the threshold curve, and the branch born
at the threshold, on the discrete trimer: each against an independent path (the
one-parameter continuation's folds, the tongue's bisection of the full linear model)."""
import numpy as np
import pytest

from dynamics.fold_curves import fold_curve, threshold_curve
from dynamics.folds import bordered
from dynamics.orbit_branches import continuation, continuation_between, \
    continuation_from_threshold
from reduced.model import TrimerParams
from reduced.steady import TrimerFamily, steady_state, with_parameter


def test_the_bordered_scalar_vanishes_where_the_matrix_is_singular_with_its_derivative():
    """g(s) of J(s) = A + s B vanishes at the s where J is singular, and dg/ds = −wᵀ B v
    there (the formula the fold corrector uses), against a central difference."""
    rng = np.random.default_rng(3)
    a, b = rng.standard_normal((6, 6)), rng.standard_normal((6, 6))
    roots = np.linalg.eigvals(np.linalg.solve(b, -a))
    s0 = float(np.real(roots[np.argmin(np.abs(np.imag(roots)) + 1e3 * (np.abs(roots) > 5))]))
    u, _, vt = np.linalg.svd(a + s0 * b)
    borders = (u[:, -1] + 0.1, vt[-1] + 0.1)
    g, v, w = bordered(a + s0 * b, *borders)
    assert abs(g) < 1e-12
    h = 1e-6
    dg = (bordered(a + (s0 + h) * b, *borders)[0] - bordered(a + (s0 - h) * b, *borders)[0]) / (2 * h)
    assert dg == pytest.approx(-w @ b @ v, rel=1e-6)


BASE = with_parameter(TrimerParams(delta=0.2), "detuning", 1.005)


def _tongue(detuning: float, params=BASE) -> float:
    """The tongue's threshold δ at γ/2ω = ``detuning``: bisection of the full linear
    model's largest Floquet multiplier over one pump period (``chiral-plates tongue``)."""
    from scipy.optimize import brentq

    from reduced.floquet import floquet

    at = lambda d: params.with_(delta=d, gamma=2 * params.omega * detuning)  # noqa: E731
    return brentq(lambda d: floquet(at(d)).max_abs_multiplier - 1, 0.0, 0.5, xtol=1e-12)


def _one_parameter_fold(detuning: float) -> float:
    """The fold of the chiral branch in δ at this detuning, from a short one-parameter
    continuation down from δ = fold + 0.01 (the parabola through the points at the turn)."""
    family = TrimerFamily(with_parameter(BASE, "detuning", detuning).with_(delta=0.05))
    return continuation(family, 0.03)["folds"][0]


@pytest.fixture(scope="module")
def curve():
    """The chiral branch's fold in δ, followed in the detuning over 1.003 … 1.009."""
    family = TrimerFamily(BASE.with_(delta=0.05))
    branch = continuation(family, 0.03)
    k = int(np.argmin([r["parameter"] for r in branch["rows"]]))
    return fold_curve(family, "detuning", branch["states"][k], branch["rows"][k]["parameter"],
                      (1.003, 1.009), (0.01, 0.3))


def test_the_fold_curve_passes_through_the_one_parameter_folds(curve):
    """At three of its points the fold curve's δ is the one-parameter continuation's fold
    at that detuning to 1e-4 (measured: ~1e-6, the parabola's own error)."""
    ps, qs = np.array(curve["points"]).T
    assert qs.min() <= 1.003 and qs.max() >= 1.009 and np.all(np.diff(qs) > 0)
    for k in np.linspace(0, len(qs) - 1, 3).astype(int):
        assert ps[k] == pytest.approx(_one_parameter_fold(qs[k]), abs=1e-4)


def test_the_threshold_curve_is_the_tongue():
    """The zero state's threshold g(0; δ, γ/2ω) = 0 of the symmetry-reduced map, followed
    in the detuning, equals the tongue's bisection of the full linear model's
    multipliers to 1e-6 at five of its points."""
    family = TrimerFamily(BASE.with_(delta=0.3))
    start = _tongue(1.005)
    out = threshold_curve(family, "detuning", start, (0.995, 1.01), (0.0, 0.5))
    ps, qs = np.array(out["points"]).T
    assert qs.min() <= 0.995 and qs.max() >= 1.01
    for k in np.linspace(0, len(qs) - 1, 5).astype(int):
        assert ps[k] == pytest.approx(_tongue(qs[k]), abs=1e-6)


def test_a_branch_asked_for_below_its_threshold_is_born_there():
    """From δ = 0.01 (no chiral state) to 0.3: the branch starts at the threshold (the
    tongue's to 1e-8), leaves the zero state upwards (supercritical), and its end is the
    steady state solved at δ = 0.3 from the averaged fixed point."""
    family = TrimerFamily(TrimerParams(delta=0.3))
    out = continuation_from_threshold(family, 0.01, 0.3)
    born = _tongue(1.0, TrimerParams())
    assert out["zero_state_at"] == pytest.approx(born, abs=1e-8)
    rows = out["rows"]
    assert rows[0]["amplitude"] == [0.0, 0.0, 0.0] and rows[0]["parameter"] == out["zero_state_at"]
    assert all(r["parameter"] > born for r in rows[1:]) and rows[-1]["parameter"] >= 0.3
    last = continuation_between(TrimerFamily(TrimerParams(delta=rows[-1]["parameter"])),
                                rows[-1]["parameter"], 0.29)["rows"][0]
    assert last["amplitude"] == pytest.approx(rows[-1]["amplitude"], rel=1e-6)
    _, read = steady_state(TrimerParams(delta=rows[-1]["parameter"]))
    assert read.amplitude == pytest.approx(rows[-1]["amplitude"], rel=1e-6)
