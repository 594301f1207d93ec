"""The plate side of a ring of five (coarse grading of examples/devices/ring5.toml): its
modes carry their C5 labels, the pumped doublet m = 2 is found by its label and is
degenerate, the plate and the discrete five-ring amplify the same travelling direction,
and an even ring's pumped run is refused with the reason."""
import dataclasses

import numpy as np
import pytest

from fem import eigen_study
from meshes import PRESETS, RingGeometry, generate_mesh

pytestmark = pytest.mark.slow


def _ring(n, side, hole):
    return generate_mesh(dataclasses.replace(PRESETS["coarse"],
                                             geometry=RingGeometry(side, hole, n)))


@pytest.fixture(scope="module")
def ring5():
    return eigen_study(_ring(5, 11.0, 4.0), n=10)


def _phase_steps(c):
    return np.angle(np.roll(c, -1) / c)


def test_the_pumped_doublet_is_found_by_its_label(ring5):
    assert list(ring5.labels) == [0, 1, 1, 2, 2, 2, 2, 1, 1, 0]
    assert ring5.pumped == (3, 4)                  # not modes 1, 2: those are m = 1
    w = ring5.omega_rad_per_us
    for i in (1, 3, 5, 7):                         # every doublet degenerate to round-off
        assert abs(w[i + 1] - w[i]) < 1e-9 * w[i]
    assert np.allclose(ring5.chiral_phase_steps("ccw"), -4 * np.pi / 5, atol=1e-9)
    s = ring5.summary()
    assert s["pumped_doublet"]["m"] == 2 and s["pumped_doublet"]["modes"] == [3, 4]
    assert s["omega1_over_omega0"] == pytest.approx(w[3] / w[0], rel=1e-15)


def test_the_plate_and_the_discrete_ring_amplify_the_same_direction(ring5):
    """The zero state's growing Floquet solution of the linear modal model (10 modes)
    pumped at δ′ = 0.1 (one pump period from t = 0) steps in phase by −4π/5 from region j
    to j+1, as the amplified mode of the discrete five-ring (reduced.floquet) does."""
    from dynamics.periodic import monodromy
    from fem.config import SimulationConfig
    from fem.modal import ModalModel
    from fem.simulation import Simulation
    from meshes import save_mesh
    from reduced.floquet import amplified_mode
    from reduced.model import TrimerParams

    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as d:
        path = save_mesh(ring5.operators.trimesh, Path(d) / "ring5.vtu")
        sim = Simulation(SimulationConfig(mesh=str(path), delta_prime=0.1, prewarp_modes=0,
                                          frequency_correction=False), modes=ring5)
        model = ModalModel(sim, 10)
    linear = model.with_pump()
    linear.nonlinear = False
    mu, vec = np.linalg.eig(monodromy(linear, 0.0, 2 * np.pi / model.gamma))
    k = int(np.argmax(np.abs(mu)))
    assert abs(mu[k]) > 1                               # above threshold
    q, qv = vec[: model.n, k], vec[model.n:, k]
    c = model.probe @ (q - 1j * qv / (model.gamma / 2))  # lock-in amplitudes at Γ/2
    # −4π/5 to the few 1e-2 rad of the Floquet solution's content beyond Γ/2 (the
    # opposite direction would be +4π/5)
    assert np.allclose(_phase_steps(c), -4 * np.pi / 5, atol=0.05)
    ring = TrimerParams.from_omega(sim.omega1 / sim.omega0, n=5, epsilon=0.0114, delta=0.089)
    y = amplified_mode(ring, 1.0)
    assert np.allclose(_phase_steps(y[:5] - 1j * y[5:] / ring.omega), ring.phase_step, atol=0.05)
    assert ring.phase_step == pytest.approx(-4 * np.pi / 5)


def test_an_even_ring_is_labelled_and_its_pumped_run_refused():
    from fem.config import SimulationConfig
    from fem.simulation import Simulation
    from meshes import save_mesh

    import tempfile
    from pathlib import Path

    r = eigen_study(_ring(4, 12.0, 3.0), n=6)
    assert r.pumped is None and list(r.labels[:3]) == [0, 1, 1]
    assert r.summary()["pumped_doublet"] is None
    with tempfile.TemporaryDirectory() as d:
        path = save_mesh(r.operators.trimesh, Path(d) / "ring4.vtu")
        with pytest.raises(ValueError, match="odd N"):
            Simulation(SimulationConfig(mesh=str(path), delta_prime=0.1), modes=r)
