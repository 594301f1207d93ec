"""The read-outs of traces, with negative controls: a classifier that always says chiral
(or never does), or a lock-in that ignores the phase, fails here."""
import numpy as np
import pytest

from dynamics.readouts import (chirality_of_phases, classify_end_state, delta_phi_max, lock_in,
                               phase_steps, refined_peaks, steady_amplitudes)

OMEGA = 54.69                      # rad/µs, the plate's ω1
T = np.arange(0.0, 6.0, 0.01)      # µs, the plate's output interval


def _ring(amplitudes, phases, envelope=None):
    env = np.ones_like(T) if envelope is None else envelope
    return np.array([a * env * np.cos(OMEGA * T + p) for a, p in zip(amplitudes, phases)])


def test_refined_peaks_find_the_true_maximum_between_samples():
    t, x = refined_peaks(T, 2.5 * np.cos(OMEGA * T + 0.3))
    _, raw = refined_peaks(T, 2.5 * np.cos(OMEGA * T + 0.3), refine=False)
    assert np.abs(x - 2.5).max() < 2e-3 * 2.5 < np.abs(raw - 2.5).max()


def test_refined_peaks_read_a_trace_with_a_third_harmonic_exactly():
    """The chiral orbit carries a 3ω component (the 1:3 resonance): the refinement fits
    it, so the maxima are exact to 1e-6; a fit of the fundamental alone reads them 7e-3 off."""
    x = 2.5 * np.cos(OMEGA * T + 0.3) + 0.02 * np.cos(3 * (OMEGA * T + 0.3) + 0.4)
    s = np.linspace(0, 2 * np.pi, 200001)
    true = (2.5 * np.cos(s) + 0.02 * np.cos(3 * s + 0.4)).max()
    _, peaks = refined_peaks(T, x)
    assert np.abs(peaks / true - 1).max() < 3e-6      # the fundamental alone: 7e-3


def test_lock_in_is_exact_for_a_harmonic_trace():
    c = lock_in(T, _ring([2.0, 1.0, 0.5], [0.3, -1.0, 2.0]), OMEGA)
    assert np.allclose(np.abs(c), [1.0, 0.5, 0.25], rtol=1e-3)
    assert np.allclose(np.angle(c), [0.3, -1.0, 2.0], atol=1e-3)


@pytest.mark.parametrize("direction, step", [("ccw", -2 * np.pi / 3), ("cw", 2 * np.pi / 3)])
def test_travelling_states_are_chiral_with_their_direction(direction, step):
    w = _ring([2.5] * 3, step * np.arange(3) + 0.7)
    out = classify_end_state(T, w, OMEGA)
    assert out["state"] == "chiral" and out["direction"] == direction
    assert out["delta_phi_max_rad"] < 1e-3
    assert np.allclose(out["phase_steps_rad"], step, atol=1e-3)
    assert np.allclose(phase_steps(T, w, OMEGA), step, atol=1e-3)


@pytest.mark.parametrize("amplitudes, phases", [
    ([2.5, 2.5, 2.5], [0.0, 0.0, 0.0]),                      # in phase (mode 0)
    ([2.5, 1.25, 1.25], [0.0, np.pi, np.pi]),                # mode 1: one region against two
    ([2.5, 2.5, 2.5], [0.0, -2.0, 2.0]),                     # uneven spacing
    ([2.5, 1.5, 2.5], [0.0, -2 * np.pi / 3, 2 * np.pi / 3]),  # even phases, unequal amplitudes
])
def test_non_chiral_states_are_recognised(amplitudes, phases):
    assert classify_end_state(T, _ring(amplitudes, phases), OMEGA)["state"] == "non-chiral"


def test_unsettled_and_decayed_records():
    growing = _ring([1.0] * 3, -2 * np.pi / 3 * np.arange(3), np.exp(0.5 * T))
    assert classify_end_state(T, growing, OMEGA)["state"] == "unsettled"
    decaying = _ring([1.0] * 3, -2 * np.pi / 3 * np.arange(3), np.exp(-1.5 * T))
    assert classify_end_state(T, decaying, OMEGA)["state"] == "decayed"
    zero = classify_end_state(T, np.zeros((3, len(T))), OMEGA)
    assert zero["state"] == "decayed" and zero["chirality"] is None


def test_chirality_and_delta_phi_max_closed_forms():
    assert chirality_of_phases(-2 * np.pi / 3 * np.arange(3)) == pytest.approx(0, abs=1e-12)
    assert chirality_of_phases([0.0, 0.0, 0.0]) == pytest.approx(3.0)
    d = 0.1   # one phase moved by d: |Σ e^{iφ}| = 2 sin(d/2), and Δφ_max = d
    assert delta_phi_max(chirality_of_phases([d, -2 * np.pi / 3, 2 * np.pi / 3])) == \
        pytest.approx(d, rel=1e-9)


def test_steady_amplitudes_none_until_settled():
    settled = _ring([2.5] * 3, [0, 1, 2])
    assert np.allclose(steady_amplitudes(T, settled), 2.5, rtol=2e-3)   # ωΔt = 0.55
    ringing = _ring([2.5] * 3, [0, 1, 2], 1 + 0.1 * np.sin(3 * T))
    assert steady_amplitudes(T, ringing) == [None] * 3
