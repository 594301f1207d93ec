"""The plate's parametric operators are one frozen, declared set, keyed by the whole
physical description and not by how a run pumps or steps it."""
import dataclasses

import numpy as np
import pytest

from fem.config import SimulationConfig
from fem.material import Material
from fem.simulation import Simulation

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def plates():
    base = SimulationConfig(mesh="coarse", prewarp_modes=0)
    same = base.replace(delta_prime=0.2, steps_per_period=50, initial="ccw")
    thick = base.replace(material=dataclasses.replace(Material(), thickness_nm=0.69).to_dict())
    damped = base.replace(stiffness_damping_us=1e-5)
    return {k: Simulation(c).plate for k, c in
            {"base": base, "same": same, "thick": thick, "damped": damped}.items()}


def test_the_key_is_the_plate_s_description(plates):
    ops = {k: p.operators for k, p in plates.items()}
    assert ops["base"].key == ops["same"].key          # the pump and the step are no part
    assert len({ops["base"].key, ops["thick"].key, ops["damped"].key}) == 3
    modes = ("mesh", "material", "prestress", "prestress_model", "nonlinear_order")
    assert ops["base"].key_of(*modes) == ops["damped"].key_of(*modes)   # damping: no mode
    with pytest.raises(dataclasses.FrozenInstanceError):
        ops["base"].k0 = None


def test_the_operators_are_the_plate_s_own(plates):
    p = plates["base"]
    ops = p.operators
    y = np.random.default_rng(0).standard_normal(ops.k0.shape[0])
    assert np.allclose(p.linear_force(y, 0.0), ops.k0 @ y + 0.1 * (ops.k_cos @ y))
    total = sum(ops.region_stiffness)
    assert np.allclose((ops.k0 - total) @ y, p.bending @ y)      # K0 = K_b + Σ ΔK_j
    assert ops.n_regions == 3 and ops.rayleigh.stiffness_us == 0.0
    assert plates["damped"].operators.rayleigh.stiffness_us == 1e-5   # the run's damping
    assert np.allclose(ops.damping @ y, ops.rayleigh.mass_per_us * (ops.mass @ y))
