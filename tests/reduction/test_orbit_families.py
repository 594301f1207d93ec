"""The four models behind one orbit-family interface (dynamics/orbits.py): the trimer
(any N), the extended model, the modal model and the full plate by harmonic balance
each set their parameter, solve, read out with named fields and continue on the one
engine, and where two of them describe the same motion they agree."""
from dataclasses import replace

import numpy as np
import pytest

from dynamics.continuation import ContinuationSettings
from dynamics.orbit_branches import continuation
from dynamics.orbits import OrbitReadout
from fem.modal import modal_model
from fem.plate_family import PlateFamily
from reduced.extended import ExtendedFamily, ExtendedParams
from reduced.model import TrimerParams
from reduced.steady import TrimerFamily
from reduction.starts import modal_family
from singlethelpers import MODE30, TRIMER

SHORT = ContinuationSettings(step=0.25)


def _check_family(family, value, n):
    """The interface's contract on one family: its parameter, a solve, a typed read-out of
    n resonators, its stability."""
    assert family.with_parameter(value).value == pytest.approx(value, rel=1e-12)
    orbit = family.solve()
    read = family.readout(orbit)
    assert isinstance(read, OrbitReadout)
    for field in (read.amplitude, read.phase_steps_rad, read.fundamental, read.third_harmonic):
        assert len(field) == n and np.all(np.isfinite(field))
    # a chiral ring: one amplitude, phase steps −2πm/N (the pumped doublet m = (N − 1)/2),
    # the motion mostly at Γ/2
    assert np.ptp(read.amplitude) < 1e-8 * read.amplitude[0]
    assert np.allclose(read.phase_steps_rad, -2 * np.pi * ((n - 1) // 2) / n, atol=1e-8)
    assert 0 < read.third_harmonic[0] < 0.05 * read.fundamental[0]
    stable, mu = family.stability(orbit)
    assert stable is True and np.all(np.diff(np.abs(mu)) <= 1e-12)
    assert np.allclose(family.unknowns(family.orbit_of(family.unknowns(orbit))),
                       family.unknowns(orbit))
    return orbit, read


@pytest.mark.parametrize("n", [3, 5, 7])
def test_the_ring_of_any_odd_n_is_a_family(n):
    ring = TrimerParams.from_omega(1.0492, n=n, epsilon=0.0105, delta=0.0915, alpha=0.0587)
    for parameter, value in (("delta-prime", 0.12), ("detuning", 1.0005), ("q-factor", 120.0)):
        _check_family(TrimerFamily(ring, parameter), value, n)
    with pytest.raises(ValueError, match="unknown parameter"):
        TrimerFamily(ring, "nope")


def test_the_extended_model_without_singlets_is_the_trimer_along_every_parameter():
    trimer, extended = TrimerFamily(TRIMER), ExtendedFamily(ExtendedParams(TRIMER, (), 1.0))
    _check_family(ExtendedFamily(ExtendedParams(TRIMER, (MODE30,), 0.1)), 0.12, 3)
    for parameter, value in (("detuning", 1.0004), ("q-factor", 130.0)):
        a = TrimerFamily(TRIMER, parameter).with_parameter(value)
        b = ExtendedFamily(ExtendedParams(TRIMER, (), 1.0), parameter).with_parameter(value)
        ra, rb = a.readout(a.solve()), b.readout(b.solve())
        assert np.allclose(ra.amplitude, rb.amplitude, rtol=1e-9)
        assert np.allclose(ra.third_harmonic, rb.third_harmonic, rtol=1e-7)
    # δ′ scales the whole pump: δ = TRIMER.delta·δ′ on the extended side
    ca = continuation(trimer, TRIMER.delta * 1.2, SHORT)
    cb = continuation(extended, 1.2, SHORT)
    assert [r["parameter"] for r in ca["rows"]] == pytest.approx(
        [TRIMER.delta * r["parameter"] for r in cb["rows"]], rel=1e-9)
    assert np.allclose([r["amplitude"] for r in ca["rows"]],
                       [r["amplitude"] for r in cb["rows"]], rtol=1e-7)


@pytest.mark.slow
def test_the_modal_model_and_the_full_plate_are_families_that_agree():
    """coarse, δ′ = 0.1: the plate's read-out (sampled traces) is its own harmonic
    coefficients, and its orbit and short branch lie on the modal ones to the modal
    truncation (amplitudes to 1e-3; the 3ω share to 10 %: 34 modes carry 94 % of it)."""
    model = modal_model("coarse", 0.1)
    modal = modal_family(model)
    orbit, read = _check_family(modal, 0.11, 3)
    plate = PlateFamily.of_modal(orbit, (1, 3, 5))
    porbit, pread = _check_family(plate, 0.11, 3)
    h = porbit.centroid_harmonics_nm()
    assert np.allclose(pread.fundamental_nm, h[1], rtol=1e-12)
    assert np.allclose(pread.third_harmonic_nm, h[3], rtol=1e-12)
    assert np.allclose(pread.amplitude_nm, read.amplitude_nm, rtol=1e-3)
    assert np.allclose(pread.third_harmonic_nm, read.third_harmonic_nm, rtol=0.1)
    with pytest.raises(ValueError, match="δ′ only"):
        PlateFamily(plate.balance, plate.guess, plate.floquet_basis, "detuning")
    # three points: the converged start, a quarter step on, one step (the plate's steps
    # are relative to δ′, the modal model's to the span); stability on the lowest 8 modes
    fem = continuation(replace(plate, guess=porbit.x, floquet_basis=model.phi[:, :8]), 0.103,
                       ContinuationSettings(step=0.05))
    ref = continuation(modal, 0.107, SHORT)
    assert len(fem["rows"]) >= 3 and all(r["stable"] for r in fem["rows"])
    ps = [r["parameter"] for r in ref["rows"]]
    for r in (r for r in fem["rows"] if r["parameter"] <= max(ps)):
        assert r["amplitude"][0] == pytest.approx(
            np.interp(r["parameter"], ps, [q["amplitude"][0] for q in ref["rows"]]), rel=1e-3)
