"""The full plate's own δ′ continuation (coarse, harmonics 1 and 3): every point it
yields is the branch's point at that δ′, as a corrector at fixed δ′ finds it."""
import numpy as np
import pytest

from fem.harmonic_balance import HarmonicBalance, solve_harmonic_balance
from fem.harmonic_continuation import continue_harmonic_balance
from studies.steadystates import lifted_start, modal_model, modal_orbit


@pytest.mark.slow
def test_the_continued_points_are_the_fixed_delta_prime_solutions():
    model = modal_model("coarse", 0.1)
    plate = model.sim.plate
    hb = HarmonicBalance(plate, (1, 3), delta_prime=0.1)
    a = solve_harmonic_balance(hb, lifted_start(hb, modal_orbit(model, "chiral")))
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
