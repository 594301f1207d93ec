"""The ring's space-time symmetry (dynamics/ring.py) checked on the amplitudes themselves:
the pumped doublet couples to itself, and both routes to 3ω land in one class."""
import numpy as np
import pytest

from dynamics.ring import phase_step, pump_phases, pumped_doublet, third_harmonic_label


def _label(values) -> set[int]:
    """The C_N labels |m| (m folded into 0 … N/2) where ``values`` over the N resonators
    has weight."""
    n = len(values)
    spectrum = np.abs(np.fft.fft(values)) / n
    return {min(k, n - k) for k in np.flatnonzero(spectrum > 1e-9)}


@pytest.mark.parametrize("n", [3, 5, 7, 9, 11])
def test_the_chiral_state_drives_one_class_at_three_omega(n):
    m = pumped_doublet(n)
    j = np.arange(n)
    a = np.exp(-2j * np.pi * m * j / n)                 # the amplified travelling member
    assert np.allclose(np.angle(a[1:] / a[:-1]), phase_step(n))
    pump = np.exp(1j * pump_phases(n))
    assert _label(np.conj(a) * pump) == {m}             # Γ − ω: the doublet itself
    cubic, pumped = a ** 3, a * pump                    # at 3ω: a³ and the pump's Γ + ω
    assert _label(cubic) == _label(pumped) == {third_harmonic_label(n)}
    assert third_harmonic_label(n) == (n - 3) // 2
