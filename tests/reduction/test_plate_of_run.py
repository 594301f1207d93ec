"""A run's plate is its whole description: material, prestress (region factors too) and
damping reach every a-priori quantity, and nothing is computed on the default plate."""
import dataclasses

import numpy as np
import pytest

from fem.config import PLATE_FIELDS, SimulationConfig
from fem.damping import RayleighDamping
from fem.material import Material, Prestress
from reduction.parameters import discrete_parameters, plate_of_run, run_singlets
from fem.simulation import Simulation

SIN_LIKE = Material(thickness_nm=0.69, youngs_modulus_pa=8e11, poisson_ratio=0.3,
                    density_kg_per_m3=2500.0)


def _fresh(config: SimulationConfig) -> Simulation:
    """The plate of ``config`` built from scratch, not through plate_of_run."""
    return Simulation(config.replace(frequency_correction=False, prewarp_modes=0))


@pytest.mark.slow
def test_a_run_with_another_material_gets_that_material_s_a_priori_parameters():
    default = SimulationConfig(mesh="coarse")
    other = default.replace(material=SIN_LIKE.to_dict())
    via_run = plate_of_run(other.to_dict())
    assert via_run.material == SIN_LIKE
    fresh = _fresh(other)
    assert np.allclose(via_run.modes.omega_rad_per_us, fresh.modes.omega_rad_per_us, rtol=1e-12)
    base = discrete_parameters(plate_of_run(default.to_dict()))
    got, want = discrete_parameters(via_run), discrete_parameters(fresh)
    for key in ("omega", "k", "delta_per_delta_prime", "epsilon", "alpha"):
        assert got[key] == pytest.approx(want[key], rel=1e-9), key
        assert abs(got[key] / base[key] - 1) > 1e-3, key       # the default plate differs
    singlets, fresh_singlets = run_singlets(other.to_dict(), 12), \
        discrete_parameters(fresh, True, 12)["internal_resonance"]
    default_singlets = run_singlets(default.to_dict(), 12)
    assert [s["mode"] for s in singlets] == [s["mode"] for s in fresh_singlets]
    for s, f, d in zip(singlets, fresh_singlets, default_singlets):
        for key in ("omega_ratio", "forcing", "tuning", "pump_own_per_delta_prime"):
            assert s[key] == pytest.approx(f[key], rel=1e-9), key
        assert abs(s["forcing"] / d["forcing"] - 1) > 1e-3


def test_the_plate_description_names_every_field_that_shapes_the_plate():
    pumping = {"delta_prime", "duration_us", "method", "initial", "steps_per_period"}
    assert not pumping & set(PLATE_FIELDS)
    for name in ("material", "stiffness_damping_us", "q_factor", "prestress_model", "sigma0_pa"):
        assert name in PLATE_FIELDS


def test_epsilon_is_the_pumped_mode_s_rate_with_stiffness_damping_too():
    d = RayleighDamping.from_q(100.0, 54.0, stiffness_us=1e-5)
    assert d.mass_proportional is None
    assert d.rate_at(54.0) == pytest.approx(0.54 + 1e-5 * 54.0 ** 2)
    assert d.epsilon(54.0, 52.0) == pytest.approx(d.rate_at(54.0) / 52.0)
    assert d.q_at(54.0) == pytest.approx(54.0 / d.rate_at(54.0))
    assert RayleighDamping.from_q(100.0, 54.0).q_at(54.0) == pytest.approx(100.0)
    with pytest.raises(ValueError):
        RayleighDamping(-1.0)


@pytest.mark.slow
def test_stiffness_damping_reaches_epsilon_and_region_factors_reach_the_plate():
    cfg = SimulationConfig(mesh="coarse", stiffness_damping_us=2e-5)
    sim = _fresh(cfg)
    w0, w1 = sim.omega0, sim.omega1
    eps = discrete_parameters(sim)["epsilon"]
    assert eps == pytest.approx((w1 / 100 + 2e-5 * w1 ** 2) / w0, rel=1e-12)
    # region factors: the static stiffness of the von Kármán plate is the eigen study's
    p = sim.plate
    prestress = Prestress(1e7, (1.2, 1.0, 0.9))
    from fem.vonkarman import VonKarmanPlate
    skew = VonKarmanPlate(sim.ops, p.material, prestress, prestress_model="prescribed",
                          nonlinear=False)
    k_static = sim.ops.stiffness_matrix(p.material, prestress)
    y = np.random.default_rng(0).standard_normal(skew.k_lin0.shape[0])
    ref = skew.T.T @ (k_static @ (skew.T @ y))
    assert np.linalg.norm(skew.k_lin0 @ y - ref) < 1e-6 * np.linalg.norm(ref)
    uniform = dataclasses.replace(prestress, region_factors=())
    plain = VonKarmanPlate(sim.ops, p.material, uniform, prestress_model="prescribed",
                           nonlinear=False)
    assert np.linalg.norm(plain.k_lin0 @ y - ref) > 1e-3 * np.linalg.norm(ref)


def test_a_material_preset_is_recorded_as_its_values():
    from fem.material import MATERIALS

    by_name = SimulationConfig.from_dict({"mesh": "coarse", "material": "graphene"})
    assert by_name.material == MATERIALS["graphene"].to_dict()
    assert by_name.key() == SimulationConfig(mesh="coarse").key()
    with pytest.raises(ValueError, match="unknown material preset 'unobtainium'"):
        SimulationConfig.from_dict({"material": "unobtainium"})
