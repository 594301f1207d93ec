"""The modal reduced-order model against the full plate operators and the full transient."""
import dataclasses

import numpy as np
import pytest

from fem.modal import ModalModel, simulate_modal
from fem.modal_operators import free_mode_basis
from reduction.parameters import discrete_parameters
from fem.config import SimulationConfig
from fem.simulation import Simulation
from fem.transient import simulate


@pytest.fixture(scope="module")
def sim():
    return Simulation(SimulationConfig(mesh="coarse", delta_prime=0.1, initial="ccw",
                                       initial_amplitude_nm=1.0, frequency_correction=False))


def test_cubic_tensor_matches_condensed_energy_and_force(sim):
    m = ModalModel(sim, 8)
    rng = np.random.default_rng(0)
    for _ in range(3):
        q = rng.standard_normal(8) * 3e-5
        y = m.phi @ q
        assert m.stretching_energy(q) == pytest.approx(sim.plate.energy(y, 0 * y, 0.0)["stretching"],
                                                       rel=1e-10)
        assert np.allclose(m.stretching_force(q), m.phi.T @ sim.plate.stretching_force(y),
                           rtol=1e-9, atol=1e-12 * np.abs(m.stretching_force(q)).max())
        d, h = rng.standard_normal(8), 1e-9
        fd = (m.stretching_energy(q + h * d) - m.stretching_energy(q - h * d)) / (2 * h)
        assert fd == pytest.approx(m.stretching_force(q) @ d, rel=1e-6)


def test_the_compiled_right_hand_side_is_the_models(sim):
    """fem/modal_rhs.py: the same ż as ``ModalModel.rhs`` to round-off, at any pump phase,
    with the modulation on (δ′ = 0.1) and the quartic engaged."""
    from fem.modal_rhs import compiled_rhs

    m = ModalModel(sim, 8)
    rhs = compiled_rhs(m)
    rng = np.random.default_rng(1)
    for t in (0.0, 0.0371, 1.9):
        z = np.concatenate([rng.standard_normal(8) * 3e-3, rng.standard_normal(8) * 0.1])
        want = m.rhs(t, z)
        assert np.abs(rhs(t, z) - want).max() <= 1e-14 * np.abs(want).max()
    # beyond the linear model's ż: the stretching force, large at a few nm
    f_nl = m.stretching_force(z[:8])
    beyond = rhs(1.9, z) - ModalModel(sim, 8, nonlinear=False).rhs(1.9, z)
    assert np.abs(f_nl).max() > 1e-3 * np.abs(want).max()
    assert np.allclose(beyond, np.concatenate([np.zeros(8), -f_nl]), rtol=0,
                       atol=1e-13 * np.abs(want).max())


def test_modal_basis_is_mass_orthonormal_with_the_eigenfrequencies(sim):
    m = ModalModel(sim, 6)
    assert np.allclose(m.phi.T @ (sim.plate.mass @ m.phi), np.eye(6), atol=1e-10)
    assert np.allclose(np.sqrt(np.diag(m.k0)), sim.modes.omega_rad_per_us[:6], rtol=1e-8)


def test_the_floquet_basis_beyond_the_run_s_modes_extends_the_modal_basis(sim):
    """More modes than the run's eigen study holds: a new study, the same leading modes."""
    n = sim.modes.modes.shape[1] + 4
    phi, lead = free_mode_basis(sim, n), ModalModel(sim, 6).phi
    assert phi.shape[1] == n
    assert np.allclose(phi.T @ (sim.plate.mass @ phi), np.eye(n), atol=1e-10)
    omega = np.sqrt(np.einsum("ij,ij->j", phi, sim.plate.k_lin0 @ phi))
    assert np.all(np.diff(omega) >= -1e-9 * omega[-1])
    assert np.allclose(omega[:6], sim.modes.omega_rad_per_us[:6], rtol=1e-8)
    # the same modes up to sign, except inside a degenerate pair, which may rotate
    overlap = np.abs(lead.T @ (sim.plate.mass @ phi[:, :6]))
    pair_sums = overlap ** 2 @ np.ones(6)
    assert np.allclose(pair_sums, 1.0, atol=1e-8)


@pytest.mark.slow
def test_modal_follows_the_full_transient(sim):
    """Same start, same pump: the envelopes agree (the FEM at a fine step)."""
    cfg = dataclasses.replace(sim.cfg, duration_us=1.5, steps_per_period=60,
                              initial_amplitude_nm=2.0, frequency_correction=True)
    full_sim = Simulation(cfg, modes=sim.modes, operators=sim.ops)
    full = simulate(cfg, progress=False, sim=full_sim)
    modal = simulate_modal(cfg, n_modes=6, progress=False, sim=full_sim)
    env = lambda r: np.abs(r.w_nm[:, r.time_us > 1.2]).max()  # noqa: E731
    assert env(modal) == pytest.approx(env(full), rel=0.01)


@pytest.mark.slow
def test_modal_run_files_and_cli(tmp_path):
    from clihelpers import last_json, run_cli
    r = run_cli("simulate", "--model", "modal", "--modes", "6", "--mesh", "coarse", "--delta-prime",
                "0.1", "--duration-us", "20", "--initial", "ccw", "--initial-amplitude-nm", "1",
                "-o", tmp_path / "run", "--snapshot-interval-us", "5", "--json")
    out = last_json(r)
    import meshio
    with meshio.xdmf.TimeSeriesReader(tmp_path / "run_fields.xdmf") as reader:
        reader.read_points_cells()
        assert reader.num_steps == 5
        t, data, _ = reader.read_data(4)
    assert t == pytest.approx(20.0) and np.abs(data["w_nm"]).max() > 1.0   # the grown state
    # continue from the end state, as the full transient does
    r = run_cli("simulate", "--model", "modal", "--modes", "6", "--mesh", "coarse", "--delta-prime",
                "0.1", "--duration-us", "0.05", "--initial-run", tmp_path / "run", "-o",
                tmp_path / "more", "--json")
    assert r.returncode == 0, r.stderr
    with np.load(tmp_path / "run.npz") as a, np.load(tmp_path / "more.npz") as b:
        assert np.allclose(b["w_nm"][:, 0], a["w_nm"][:, -1], rtol=1e-9, atol=1e-12)
    assert out["model"] == "modal" and out["steady_amplitude_nm"] is not None
    assert np.allclose(out["phase_steps_rad"], -2 * np.pi / 3, atol=0.05)
    assert out["end_state"]["state"] == "chiral" and out["end_state"]["direction"] == "ccw"
    assert (tmp_path / "run.csv").read_text().startswith("time_us,w0_nm,w1_nm,w2_nm")
    par = last_json(run_cli("modal-parameters", "--mesh", "coarse", "--json"))
    assert {"omega", "k", "delta_per_delta_prime", "epsilon", "alpha", "internal_resonance"} <= set(par)
    assert [e["mode"] for e in par["internal_resonance"]] == [30, 33]


def test_a_priori_parameters_are_consistent(sim):
    par = discrete_parameters(sim)
    assert par["omega"] == pytest.approx(sim.omega1 / sim.omega0)
    from reduced.model import TrimerParams   # the operators' ring reproduces ω1/ω0 exactly
    assert TrimerParams(k=par["k"]).omega == pytest.approx(par["omega"], rel=1e-6)
    assert 0.8 < par["delta_per_delta_prime"] < 1.0                     # tension share × own part
    assert par["epsilon"] == pytest.approx(sim.omega1 / 100 / sim.omega0)
    assert par["alpha"] > 0 and par["cubic_cross_to_self"] < 0.1
    prescribed = discrete_parameters(Simulation(dataclasses.replace(
        sim.cfg, prestress_model="prescribed"), modes=sim.modes, operators=sim.ops))
    assert prescribed["delta_per_delta_prime"] > par["delta_per_delta_prime"]  # no redistribution


def test_modal_tangent_is_the_exact_derivative(sim):
    m = ModalModel(sim, 8)
    rng = np.random.default_rng(5)
    q, h = rng.standard_normal(8) * 3e-5, 1e-10
    fd = np.column_stack([(m.force(q + h * e, 0.3) - m.force(q - h * e, 0.3)) / (2 * h)
                          for e in np.eye(8)])
    assert np.allclose(m.tangent(q, 0.3), fd, rtol=1e-6, atol=1e-8 * np.abs(fd).max())
    assert np.allclose(m.tangent(q, 0.3), m.tangent(q, 0.3).T)


@pytest.mark.slow
def test_full_and_modal_runs_continue_each_other(sim, tmp_path):
    """A modal run continued by the full plate and that by the modal model: each starts
    at the time and state the previous one ended in (a full run ends on its step grid,
    past the last sample)."""
    cfg = dataclasses.replace(sim.cfg, duration_us=0.2, steps_per_period=40, prewarp_modes=0)
    a = simulate_modal(cfg, tmp_path / "a", n_modes=6, progress=False)
    full_cfg = cfg.replace(initial_run=str(tmp_path / "a"))
    b = simulate(full_cfg, tmp_path / "b", progress=False,
                 sim=Simulation(full_cfg, modes=sim.modes, operators=sim.ops))
    c = simulate_modal(cfg.replace(initial_run=str(tmp_path / "b")), tmp_path / "c", n_modes=6,
                       progress=False)
    for first, then in ((a, b), (b, c)):
        end = first.final_state
        assert then.time_us[0] == pytest.approx(end.t, abs=1e-12)
        # the modal projection of the full state keeps the six modes' part of it
        assert np.allclose(then.w_nm[:, 0], 1e3 * (sim.plate.probe @ end.x), rtol=0,
                           atol=2e-3 * np.abs(first.w_nm).max())
    assert c.time_us[-1] == pytest.approx(b.final_state.t + 0.2, abs=1e-9)


@pytest.mark.parametrize("delta_prime, initial, duration_us, expected", [
    (0.1, "mode1", 30.0, ("chiral", "ccw")),       # the paper's protocol
    (0.2, "mode1", 30.0, ("non-chiral", None)),    # the plate's other state at δ′ = 0.2
    (0.1, "cw", 30.0, ("unsettled", None)),        # the unpumped direction never locks
    (0.1, "mode1", 6.0, ("unsettled", None)),      # still growing
])
def test_end_states_are_classified_by_what_the_run_did(sim, delta_prime, initial, duration_us,
                                                       expected):
    """Negative controls of the chirality read-out on real runs (12-mode model of
    `coarse`): not every run ends ccw, and the classifier says so."""
    cfg = dataclasses.replace(sim.cfg, delta_prime=delta_prime, initial=initial,
                              initial_amplitude_nm=0.005 if initial == "mode1" else 1.0,
                              duration_us=duration_us)
    end = simulate_modal(cfg, n_modes=12, progress=False, sim=sim).meta["results"]["end_state"]
    assert (end["state"], end["direction"]) == expected
    if end["state"] == "non-chiral":
        assert end["delta_phi_max_rad"] > 1.0 and max(end["amplitude"]) > 1.1 * min(end["amplitude"])


def test_a_prepared_plate_of_another_membrane_lends_its_operators_not_its_modes(sim):
    """modal_simulation reuses a prepared Simulation's operators on the same mesh, and its
    eigen study only for the same membrane and σ0: a sweep over σ0 on one mesh gets each
    case's own ω1 (reusing the modes gave the first case's)."""
    from fem.modal import modal_simulation

    stiffer = dataclasses.replace(sim.cfg, sigma0_pa=2 * sim.cfg.sigma0_pa)
    lent = modal_simulation(stiffer, sim)
    assert lent.ops is sim.ops
    assert lent.omega1 == pytest.approx(Simulation(stiffer, operators=sim.ops).omega1, rel=1e-12)
    assert lent.omega1 > 1.3 * sim.omega1                   # ω ∝ √σ0 for a membrane
    same = modal_simulation(dataclasses.replace(sim.cfg, delta_prime=0.2), sim)
    assert same.modes is sim.modes
