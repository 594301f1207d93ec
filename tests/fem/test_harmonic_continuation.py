"""The full plate's own δ′ continuation (the one engine on HarmonicBranch): every point
it finds (coarse, harmonics 1 and 3) is the branch's point at that δ′, as a corrector at
fixed δ′ finds it."""
import numpy as np
import pytest

from dynamics.continuation import ContinuationSettings, continue_branch
from fem.harmonic_balance import HarmonicBalance, solve_harmonic_balance
from fem.harmonic_continuation import HarmonicBranch, orbit_pair
from fem.modal import modal_model
from fem.steady import lifted_start
from reduction.starts import apriori_chiral_orbit


@pytest.mark.slow
def test_the_continued_points_are_the_fixed_delta_prime_solutions():
    model = modal_model("coarse", 0.1)
    hb = HarmonicBalance.of_modal(model, (1, 3), delta_prime=0.1)
    plate = hb.plate
    a = solve_harmonic_balance(hb, lifted_start(hb, apriori_chiral_orbit(model)))
    b = solve_harmonic_balance(HarmonicBalance(plate, (1, 3), delta_prime=0.103), a.x)
    found = []
    problem = HarmonicBranch(b.problem)
    branch = continue_branch(problem, *orbit_pair(a, b), (0.05, 0.112),
                             ContinuationSettings(step=0.06, max_points=6),
                             progress=lambda point: found.append(problem.last))
    p = branch.parameters[2:]
    assert len(found) == len(p) >= 2 and np.all(np.diff([0.103, *p]) > 0)
    assert p[-1] == 0.112 and branch.stop_reason == "reached the end of the parameter range"
    assert all(q.step <= 0.06 * (1 + 1e-9) for q in branch.points[2:])
    for orbit in found:
        at = HarmonicBalance(plate, (1, 3), delta_prime=orbit.problem.delta_prime)
        fixed = solve_harmonic_balance(at, a.x)
        err = orbit.problem.norm(fixed.x - orbit.x) / orbit.problem.norm(orbit.x)
        assert err < 1e-6
