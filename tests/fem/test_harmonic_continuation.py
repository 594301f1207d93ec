"""The full plate's own δ′ continuation: every point it yields (coarse, harmonics 1 and 3)
is the branch's point at that δ′, as a corrector at fixed δ′ finds it; and its step control
goes round a fold far sharper than its steps (an analytic branch in place of the plate)."""
from types import SimpleNamespace

import numpy as np
import pytest

import fem.harmonic_continuation as hc
from fem.harmonic_balance import HarmonicBalance, solve_harmonic_balance
from fem.harmonic_continuation import continue_harmonic_balance
from fem.modal import modal_model
from fem.steady import lifted_start
from reduction.starts import apriori_chiral_orbit


@pytest.mark.slow
def test_the_continued_points_are_the_fixed_delta_prime_solutions():
    model = modal_model("coarse", 0.1)
    plate = model.sim.plate
    hb = HarmonicBalance(plate, (1, 3), delta_prime=0.1)
    a = solve_harmonic_balance(hb, lifted_start(hb, apriori_chiral_orbit(model)))
    b = solve_harmonic_balance(HarmonicBalance(plate, (1, 3), delta_prime=0.103), a.x)
    steps = list(continue_harmonic_balance(a, b, step=0.06, bounds=(0.05, 0.112), max_points=4))
    p = [s.orbit.problem.delta_prime for s in steps]
    assert len(steps) >= 2 and np.all(np.diff([0.103, *p]) > 0) and p[-1] > 0.112
    assert all(s.step <= 0.06 * (1 + 1e-9) for s in steps)
    for s in steps:
        at = HarmonicBalance(plate, (1, 3), delta_prime=s.orbit.problem.delta_prime)
        fixed = solve_harmonic_balance(at, a.x)
        err = s.orbit.problem.norm(fixed.x - s.orbit.x) / s.orbit.problem.norm(s.orbit.x)
        assert err < 1e-6


class _Scalar:
    """The interface of a HarmonicBalance that the continuation uses, for one unknown x."""

    def __init__(self, delta_prime):
        self.delta_prime = delta_prime

    def at(self, delta_prime):
        return _Scalar(delta_prime)

    def norm(self, v):
        return float(np.sqrt(v @ v))

    def mass_times(self, v):
        return v


def _sharp_fold(eps):
    """A branch with straight arms and a tip of radius ~eps: δ′ = 1 − (√(u² + ε²) − ε),
    x = 1 + u; and its hyperplane corrector, the interface of solve_on_branch."""
    def p(u):
        return 1 - (np.sqrt(u * u + eps * eps) - eps)

    def orbit(u):
        return SimpleNamespace(x=np.array([1.0 + u]), problem=_Scalar(p(u)))

    def corrector(problem, x0, tangent, tol, max_iterations):
        (tx,), tp, p0, x0 = tangent[0], tangent[1], problem.delta_prime, float(x0[0])
        u = x0 - 1
        for _ in range(max_iterations):
            g = tx * (1 + u - x0) / x0 ** 2 + tp * (p(u) - p0) / p0
            du = g / (tx / x0 ** 2 - tp * u / np.sqrt(u * u + eps * eps) / p0)
            u -= du
            if abs(du) < 1e-14:
                return orbit(u)
        raise RuntimeError("the corrector did not converge")
    return orbit, corrector


# (tip radius, start u, step): starts that bring a long secant up to the tip. Limiting the
# angle between consecutive secants stopped at each of them (every step down to ~1e-7
# rejected, as the `coarse` plate stopped at the 1:3 loop's upper fold); the turn over the
# new step alone does not.
@pytest.mark.parametrize("eps, u0, step", [(1e-3, -0.19, 0.03), (1e-3, -0.165, 0.01),
                                           (1e-3, -0.155, 0.03), (1e-4, -0.185, 0.01)])
def test_the_step_control_goes_round_a_fold_sharper_than_its_steps(monkeypatch, eps, u0, step):
    orbit, corrector = _sharp_fold(eps)
    monkeypatch.setattr(hc, "solve_on_branch", corrector)
    steps = list(continue_harmonic_balance(orbit(u0 - 0.005), orbit(u0), step, (0.5, 1.5),
                                           max_points=400))
    u = np.array([s.orbit.x[0] - 1 for s in steps])
    assert np.all(np.diff(u) > 0)               # along the branch, never back
    assert u[-1] > 0.45 and len(steps) < 200   # round the tip and down the far arm
    assert max(s.orbit.problem.delta_prime for s in steps) > 1 - 1e-4   # the tip resolved
