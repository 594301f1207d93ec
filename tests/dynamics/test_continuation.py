"""The continuation engine's step control, on an analytic branch with a fold far sharper
than its steps (the kind of fold the plate's 1:3 loop has), and its fold finder."""
import numpy as np
import pytest

from dynamics.continuation import ContinuationSettings, continue_branch, folds


class SharpFold:
    """δ′ = 1 − (√(s² + ε²) − ε), x = 1 + s: straight arms and a tip of radius ~ε, with an
    exact hyperplane corrector, in the plate's relative coordinates (x/|x|, δ′/δ′)."""

    def __init__(self, eps):
        self.eps = eps

    def p(self, s):
        return 1 - (np.sqrt(s * s + self.eps ** 2) - self.eps)

    def point(self, s):
        return np.array([1.0 + s]), self.p(s)

    def scales(self, u, p):
        return abs(u[0]), p

    def inner(self, a, b):
        return float(a @ b)

    def stability(self, u, p):
        return None, None

    def correct(self, u, p, du, dp, scales):
        su, sp = scales
        x0, p0, s = float(u[0]), p, float(u[0]) - 1
        for it in range(1, 30):
            g = du[0] * (1 + s - x0) / su + dp * (self.p(s) - p0) / sp
            dg = du[0] / su - dp * s / np.sqrt(s * s + self.eps ** 2) / sp
            s -= g / dg
            if abs(g / dg) < 1e-14:
                return np.array([1.0 + s]), self.p(s), it
        raise RuntimeError("the corrector did not converge")


# (tip radius, start s, step): starts that bring a long secant up to the tip. Limiting the
# angle between consecutive secants stopped at each of them (every step down to ~1e-7
# rejected, as the `coarse` plate stopped at the 1:3 loop's upper fold); the turn over the
# new step alone does not.
@pytest.mark.parametrize("eps, s0, step", [(1e-3, -0.19, 0.03), (1e-3, -0.165, 0.01),
                                           (1e-3, -0.155, 0.03), (1e-4, -0.185, 0.01)])
def test_the_step_control_goes_round_a_fold_sharper_than_its_steps(eps, s0, step):
    fold = SharpFold(eps)
    branch = continue_branch(fold, fold.point(s0 - 0.005), fold.point(s0), (0.5, 1.5),
                             ContinuationSettings(step=step, max_points=400))
    s = np.array([q.u[0] - 1 for q in branch.points])
    assert not branch.stuck and np.all(np.diff(s) > 0)     # along the branch, never back
    assert s[-1] > 0.45 and len(s) < 200                   # round the tip and down the far arm
    assert branch.parameters.max() > 1 - 1e-4             # the tip resolved
    # one fold, placed to within the tip's size (the points there are that far apart)
    assert len(branch.folds) == 1 and abs(branch.folds[0] - 1) < 2 * eps


def test_a_corrector_that_always_fails_stops_the_branch_with_its_reason():
    class Failing(SharpFold):
        def correct(self, *args):
            raise RuntimeError("no convergence here")
    fold = Failing(1e-3)
    branch = continue_branch(fold, fold.point(-0.2), fold.point(-0.19), (0.5, 1.5))
    assert branch.stuck and "no convergence here" in branch.stop_reason
    assert len(branch.points) == 2


def test_folds_are_the_vertices_where_the_parameter_turns():
    s = np.linspace(-1.0, 1.0, 21)
    p = 0.3 - 0.1 * (s - 0.05) ** 2                        # one turn at p = 0.3
    assert folds(p, s) == [pytest.approx(0.3, rel=1e-12)]
    assert folds(s, s) == []


@pytest.mark.parametrize("bounds", [(0.5, 1.5), (0.5, 0.9999)])
def test_the_branch_ends_on_the_end_of_its_range(bounds):
    """The step that would pass an end of the range lands on it, on the branch: round the
    fold down to p = 0.5, or at p = 0.9999 just before the fold, on the near arm."""
    fold = SharpFold(1e-3)
    branch = continue_branch(fold, fold.point(-0.2), fold.point(-0.195), bounds,
                             ContinuationSettings(step=0.03, max_points=400))
    last = branch.points[-1]
    assert branch.stop_reason == "reached the end of the parameter range" and not branch.stuck
    assert last.parameter == bounds[0 if bounds[1] > 1 else 1]
    assert all(bounds[0] < q.parameter < bounds[1] for q in branch.points[:-1])
    s = last.u[0] - 1                       # the landed point is the branch's at that p
    assert fold.p(s) == pytest.approx(last.parameter, abs=1e-12) and (s > 0) == (bounds[1] > 1)
