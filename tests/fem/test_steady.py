"""Steady states of the modal plate model (coarse) without transients."""
import numpy as np
import pytest

from dynamics.periodic import flow
from fem import steady as fs
from fem.modal import modal_model
from reduction.starts import apriori_chiral_start


@pytest.fixture(scope="module")
def model():
    return modal_model("coarse", 0.1, modes=12)


def test_the_rotation_in_modal_coordinates_is_a_symmetry(model):
    r = fs.rotation_in_modes(model)
    assert np.allclose(r.T @ r, np.eye(model.n), atol=1e-10)
    assert np.allclose(np.linalg.matrix_power(r, 3), np.eye(model.n), atol=1e-10)
    # it commutes with the unmodulated stiffness and permutes the regions' modulation
    assert np.allclose(r @ model.k0, model.k0 @ r, rtol=0, atol=1e-8 * np.abs(model.k0).max())


def test_the_chiral_orbit_is_the_settled_transient(model):
    """Same model, same pump: the orbit found in a few Newton steps over T/6 is where a
    30 µs transient from the ccw mode settles (the read-outs agree to 2e-4; the orbit is
    the exact maximum of the period, the transient the peaks of its last 3 µs)."""
    from fem.modal import simulate_modal
    orbit, read = fs.steady_state(model, "chiral", apriori_chiral_start(model))
    cfg = model.sim.cfg.replace(duration_us=30.0, initial="ccw", initial_amplitude_nm=1.0)
    run = simulate_modal(cfg, n_modes=model.n, progress=False, sim=model.sim)
    assert np.allclose(read.amplitude_nm, run.summary["steady_amplitude_nm"], rtol=2e-4)
    assert orbit.stable and np.allclose(read.phase_steps_rad, -2 * np.pi / 3, atol=1e-8)
    # the orbit really is one of the whole period: flowed T without the symmetry it returns
    p = orbit.problem
    z_t, *_ = flow(model, orbit.z0, p.t0, p.t0 + p.period, 1e-10, jacobian=False)
    assert np.linalg.norm(z_t - orbit.z0) < 1e-7 * np.linalg.norm(orbit.z0)
