"""The extended model's slow flow (reduced/extended_averaging.py): exactly the trimer's
averaged theory at zero coupling, and at the plate's coupling the fixed point is the
first harmonic of the exact orbit (reduced/extended.py, an independent path)."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from reduced.averaging import complex_averaged_rhs, fixed_point_amplitude
from reduced.extended import ExtendedParams, Singlet, chiral_steady_state
from reduced.extended_averaging import (averaged_rhs, centroid_amplitude, chiral_fixed_point,
                                        predict_ratio_averaged, stability)
from singlethelpers import MODE30, MODE33, TRIMER


def test_zero_coupling_is_the_trimers_averaged_theory():
    free = ExtendedParams(TRIMER, (Singlet(3.05, 0.0105),), 0.1)
    a, b = chiral_fixed_point(free)
    assert 2 * abs(a) == pytest.approx(fixed_point_amplitude(TRIMER), rel=1e-12)
    assert np.abs(b).max() < 1e-14
    assert predict_ratio_averaged(free, 2.0)["ratio"] == pytest.approx(
        fixed_point_amplitude(TRIMER.with_(delta=2 * TRIMER.delta)) / fixed_point_amplitude(TRIMER),
        rel=1e-12)
    # trajectories: the A follow eq:complexavgeoms, the B decay on their own
    y0 = np.array([0.3 + 0.1j, -0.2j, 0.1, 0.05 - 0.02j])
    t = np.linspace(0, 300, 61)

    def split(f):
        return lambda tt, u: np.concatenate([(v := f(tt, u[:len(u) // 2] + 1j * u[len(u) // 2:])).real,
                                             v.imag])
    ext = solve_ivp(split(lambda tt, y: averaged_rhs(tt, y, free)), (0, 300),
                    np.r_[y0.real, y0.imag], t_eval=t, rtol=1e-11, atol=1e-13).y
    tri = solve_ivp(split(lambda tt, y: complex_averaged_rhs(tt, y, TRIMER)), (0, 300),
                    np.r_[y0[:3].real, y0[:3].imag], t_eval=t, rtol=1e-11, atol=1e-13).y
    assert np.abs(ext[[0, 1, 2, 4, 5, 6]] - tri).max() < 1e-9


@pytest.mark.parametrize("n", [5, 7])
def test_a_larger_rings_chiral_fixed_point_is_its_pumped_doublets(n):
    """N = 5, 7 without singlets: the chiral state of the doublet m = (N − 1)/2 (phase step
    −2πm/N) at the ring's averaged amplitude, and its doubling ratio the paper's rule's (a
    chiral state of m = 1 is no fixed point there: the solve fell to a = 0)."""
    from reduced.model import TrimerParams

    ring = TrimerParams(epsilon=0.0116, delta=0.089, k=TrimerParams.coupling_for(1.142, n),
                        alpha=0.0563, n=n)
    plain = ExtendedParams(ring, (), 0.1)
    a, _ = chiral_fixed_point(plain)
    assert 2 * abs(a) == pytest.approx(fixed_point_amplitude(ring), rel=1e-12)
    assert predict_ratio_averaged(plain, 2.0)["ratio"] == pytest.approx(
        fixed_point_amplitude(ring.with_(delta=2 * ring.delta)) / fixed_point_amplitude(ring),
        rel=1e-12)


def test_the_fixed_point_is_the_orbits_first_harmonic():
    """At the plate's coupling the slow flow's a, b are the exact orbit's ω and 3ω
    Fourier amplitudes to the order of averaging (ε, δ ~ 1e-2)."""
    params = ExtendedParams(TRIMER, (MODE30, MODE33), 0.1)
    a, b = chiral_fixed_point(params)
    assert np.all(stability(params, a, b).real < 0)
    orbit, amplitude = chiral_steady_state(params)
    p = orbit.problem
    tau = p.t0 + np.linspace(0.0, p.period, 2048, endpoint=False)
    y = orbit.sample(tau)
    om = TRIMER.gamma_value / 2
    first = 2 * abs(np.mean(y[0] * np.exp(-1j * om * tau)))
    third = [2 * abs(np.mean(y[k] * np.exp(-3j * om * tau))) for k in (3, 4)]
    assert 2 * abs(a) == pytest.approx(first, rel=2e-4)
    assert 2 * np.abs(b) == pytest.approx(third, rel=1e-2)
    assert centroid_amplitude(params, a, b) == pytest.approx(amplitude, rel=5e-3)
    # and the coupling matters at this size: without it 3ω is absent
    assert 2 * abs(b[0]) > 0.01


def test_the_singlet_lowers_the_averaged_doubling_ratio():
    plain = predict_ratio_averaged(ExtendedParams(TRIMER, (), 0.1), 2.0)
    coupled = predict_ratio_averaged(ExtendedParams(TRIMER, (MODE30,), 0.1), 2.0)
    assert coupled["stable"] and coupled["ratio"] < plain["ratio"] - 0.01
