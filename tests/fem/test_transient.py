"""The nonlinear plate transient on the coarse mesh (short runs)."""
import dataclasses
import json

import numpy as np
import pytest

from dynamics.integrators import discrete_frequency
from fem.config import SimulationConfig
from fem.simulation import Simulation
from fem.transient import simulate

BASE = SimulationConfig(mesh="coarse", delta_prime=0.0, duration_us=1.0, q_factor=1e12,
                        steps_per_period=40, initial="mode1", initial_amplitude_nm=0.001,
                        frequency_correction=False, prewarp_modes=0, newton_tol=1e-10)


@pytest.fixture(scope="module")
def sim():
    return Simulation(BASE)


def _with(sim, **changes):
    """A Simulation sharing operators and modes, with other settings."""
    cfg = dataclasses.replace(sim.cfg, **changes)
    return cfg, Simulation(cfg, modes=sim.modes, operators=sim.ops)


def _frequency(t, x):
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    tc = t[up] - x[up] * (t[1] - t[0]) / (x[up + 1] - x[up])
    return 2 * np.pi / np.mean(np.diff(tc))


def test_linear_mode_rings_at_its_discrete_frequency(sim):
    cfg, s = _with(sim, nonlinear=False, method="newmark", duration_us=1.5)
    r = simulate(cfg, progress=False, sim=s)
    measured = _frequency(r.time_us, r.w_nm[0])
    assert measured == pytest.approx(discrete_frequency(s.integrator, s.omega1, s.dt), rel=2e-4)
    assert measured == pytest.approx(s.omega1, rel=2e-2)


@pytest.mark.slow
def test_prewarped_modes_ring_at_their_exact_frequencies(sim):
    """With the lowest modes prewarped the scheme rings mode 1 at ω1 itself, where the
    plain trapezoidal rule at 40 steps per period is 2e-3 slow."""
    for start, k in (("mode1", 1), ("mode3", 3)):
        cfg, s = _with(sim, nonlinear=False, method="newmark", duration_us=1.5,
                       prewarp_modes=6, initial=start)
        r = simulate(cfg, progress=False, sim=s)
        exact = s.modes.omega_rad_per_us[k]
        assert discrete_frequency(s.integrator, exact, s.dt) < exact * (1 - 1e-3)
        assert _frequency(r.time_us, r.w_nm[0]) == pytest.approx(exact, rel=1e-4)
        assert r.meta["prewarp"]["modes"] == 6 and s.gamma == 2 * s.omega1


def _energy_drift(sim, steps_per_period):
    from dynamics.linsolve import Factorized
    cfg, s = _with(sim, method="newmark", initial="mode0", initial_amplitude_nm=2.5,
                   steps_per_period=steps_per_period)
    p, integ = s.plate, s.integrator
    y0, v0 = s.initial_state()
    solve_mass = Factorized(p.mass).solve
    st = integ.init(p, y0, v0, 0.0, solve_mass, s.initial_acceleration(y0, v0, solve_mass))
    factor = Factorized(integ.step_matrix(p, y0, 0.0, s.dt)).solve
    e0 = p.energy(st.x, st.v, 0.0)
    total = []
    for _ in range(2 * steps_per_period):           # two periods
        st = integ.step(p, st, s.dt, factor, tol=1e-10, max_iterations=60)
        total.append(p.energy(st.x, st.v, st.t)["total"])
    return e0, np.abs(np.array(total) / e0["total"] - 1).max()


@pytest.mark.slow
def test_nonlinear_undamped_energy_is_conserved_by_trapezoidal_rule(sim):
    """Kinetic + bending + prestress + stretching energy: bounded, second-order error."""
    e0, drift60 = _energy_drift(sim, 60)
    _, drift30 = _energy_drift(sim, 30)
    assert e0["stretching"] > 1e-3 * e0["total"]      # the nonlinearity is engaged
    assert drift60 < 5e-4
    assert drift30 / drift60 > 3.0                     # ≈ 4: O(Δt²)


@pytest.mark.slow
def test_hardening_matches_single_mode_estimate(sim):
    """ω(A) ≈ ω0 + 3βA²/(8ω0) with β from the condensed stretching energy of mode 0."""
    freqs = {}
    for amp in (0.001, 2.5):
        cfg, s = _with(sim, initial="mode0", initial_amplitude_nm=amp, duration_us=0.7,
                       steps_per_period=50)
        r = simulate(cfg, progress=False, sim=s)
        freqs[amp] = _frequency(r.time_us, r.w_nm[0]) * s.omega0 / discrete_frequency(
            s.integrator, s.omega0, s.dt)
    y, _ = s.initial_state()          # mode 0 at 2.5 nm peak, free coordinates
    m_q = y @ (s.plate.mass @ y)      # generalized mass of this shape
    e = s.plate.energy(y, 0 * y, 0.0)["stretching"]
    beta = 4 * e / m_q                 # U = ¼ β m q⁴ with q = 1 at this amplitude
    estimate = s.omega0 + 3 * beta / (8 * s.omega0)
    assert freqs[2.5] > freqs[0.001] * (1 + 1e-4)     # hardening
    assert freqs[2.5] - freqs[0.001] == pytest.approx(estimate - s.omega0, rel=0.1)


@pytest.mark.slow
def test_inplane_inertia_agrees_with_quasi_static(sim):
    """Keeping in-plane inertia changes the centroid traces negligibly (hence quasi-static)."""
    from fem.inplane_inertia import VonKarmanPlateInPlaneInertia
    from dynamics.linsolve import Factorized
    cfg, s = _with(sim, delta_prime=0.1, initial="ccw", initial_amplitude_nm=3.0,
                   q_factor=100.0, frequency_correction=True)
    p, integ, dt = s.plate, s.integrator, s.dt
    dyn = VonKarmanPlateInPlaneInertia(p)
    y0, v0 = s.initial_state()
    x0 = np.concatenate([y0, dyn.initial_inplane(y0)])
    states = {}
    for name, prob, z0 in (("quasi-static", p, y0), ("inertia", dyn, x0)):
        st = integ.init(prob, z0, np.concatenate([v0, np.zeros(len(z0) - len(v0))]), 0.0,
                        Factorized(prob.mass).solve)
        factor = Factorized(integ.step_matrix(prob, z0, 0.0, dt)).solve
        trace = []
        for _ in range(int(0.25 / dt)):
            st = integ.step(prob, st, dt, factor, tol=1e-9, max_iterations=60)
            trace.append(p.probe @ st.x[: len(y0)])
        states[name] = np.array(trace)
    a, b = states["quasi-static"], states["inertia"]
    assert np.abs(a - b).max() < 1e-2 * np.abs(a).max()


@pytest.mark.slow
def test_modulated_growth_matches_modal_floquet(sim):
    """Above threshold the linear FEM run grows at the rate of the Floquet multiplier of
    the same discretisation projected on its lowest modes."""
    from fem.modal import linear_floquet_growth
    cfg, s = _with(sim, delta_prime=0.2, q_factor=100.0, nonlinear=False, initial="ccw",
                   duration_us=2.2, steps_per_period=50, frequency_correction=True,
                   newton_tol=1e-7)      # the rate is checked to 2 %: no need of 1e-10
    r = simulate(cfg, progress=False, sim=s)
    t, w = r.time_us, np.abs(r.w_nm).max(axis=0)
    env = [w[(t >= t0) & (t < t0 + 0.2)].max() for t0 in (0.8, 2.0)]
    measured = np.log(env[1] / env[0]) / 1.2
    predicted = linear_floquet_growth(s, n_modes=6)
    assert measured == pytest.approx(predicted, rel=0.02)


def _decay_rate(sim, rotation_deg):
    cfg, s = _with(sim, delta_prime=0.01, q_factor=100.0, initial="ccw", nonlinear=False,
                   initial_rotation_deg=rotation_deg, duration_us=2.5, steps_per_period=40,
                   prewarp_modes=6, newton_tol=1e-9)
    r = simulate(cfg, progress=False, sim=s)
    env = [np.abs(r.w_nm[:, (r.time_us >= t0) & (r.time_us < t0 + 0.2)]).max() for t0 in (0.5, 2.3)]
    return np.log(env[1] / env[0]) / 1.8, s


@pytest.mark.slow
def test_below_threshold_the_pumped_quadratures_decay_at_the_floquet_rates(sim):
    """δ′ = 0.01 (below threshold): the ccw mode started in the amplified quadrature decays
    at the least negative Floquet rate of the modal system, the other quadrature as much
    faster; without the pump both would decay at α_dM/2 = ω1/2Q. (Prewarped: the scheme
    rings ω1 exactly, so the pump 2ω1 is resonant in both.)"""
    from fem.modal import linear_floquet_growth
    slow, s = _decay_rate(sim, 45.0)
    fast, _ = _decay_rate(sim, 135.0)
    damping = s.omega1 / (2 * 100.0)
    floquet = linear_floquet_growth(s, n_modes=6)
    assert -damping < floquet < 0                              # below threshold, but pumped
    assert slow == pytest.approx(floquet, rel=0.03)
    assert fast == pytest.approx(-2 * damping - floquet, rel=0.03)


@pytest.mark.slow
def test_run_files_resume_and_contract(sim, tmp_path, monkeypatch):
    from fem import transient

    cfg, s = _with(sim, delta_prime=0.1, q_factor=100.0, duration_us=0.6,
                   checkpoint_interval_us=0.2, newton_tol=1e-8, snapshot_interval_us=0.05)
    full = simulate(cfg, tmp_path / "full", progress=False, sim=s)

    class Interrupted(Exception):
        pass

    real_checkpoint, count = transient.save_checkpoint, {"n": 0}

    def checkpoint_then_die(*args, **kwargs):   # the process dies after its 2nd checkpoint
        real_checkpoint(*args, **kwargs)
        count["n"] += 1
        if count["n"] == 2:
            raise Interrupted
    monkeypatch.setattr(transient, "save_checkpoint", checkpoint_then_die)
    with pytest.raises(Interrupted):
        simulate(cfg, tmp_path / "cut", progress=False, sim=s)
    monkeypatch.setattr(transient, "save_checkpoint", real_checkpoint)
    assert (tmp_path / "cut.ckpt.npz").exists() and not (tmp_path / "cut.npz").exists()
    resumed = simulate(cfg, tmp_path / "cut", resume=True, progress=False, sim=s)
    assert np.allclose(resumed.w_nm, full.w_nm, rtol=0, atol=1e-9 * np.abs(full.w_nm).max())
    assert not (tmp_path / "cut.ckpt.npz").exists()
    # field snapshots: a ParaView time series whose vertex values match the centroid-free
    # state at t = 0 and survive the interruption
    import meshio
    series = {}
    for name in ("full", "cut"):
        with meshio.xdmf.TimeSeriesReader(tmp_path / f"{name}_fields.xdmf") as reader:
            points, cells = reader.read_points_cells()
            series[name] = [reader.read_data(k) for k in range(reader.num_steps)]
    assert len(series["full"]) == 13 and len(points) == s.trimesh.mesh.p.shape[1]
    assert np.allclose([t for t, _, _ in series["full"]], np.arange(13) * 0.05)
    w0 = s.ops.clamp[s.ops.vertex_dofs] @ s.initial_state()[0] * 1e3
    assert np.allclose(series["full"][0][1]["w_nm"], w0, atol=1e-6 * np.abs(w0).max())
    for (_, a, _), (_, b, _) in zip(series["full"], series["cut"]):
        assert np.allclose(a["w_nm"], b["w_nm"], atol=1e-6 * np.abs(w0).max())
    assert str(tmp_path / "full_fields.xdmf") in json.loads((tmp_path / "full.json").read_text())["files"]
    meta = json.loads((tmp_path / "full.json").read_text())
    assert {"omega0_rad_per_us", "omega1_rad_per_us", "gamma_rad_per_us", "newton", "wall_s",
            "versions", "config", "mesh"} <= set(meta)
    header = (tmp_path / "full.csv").read_text().splitlines()[0]
    assert header == "time_us,w0_nm,w1_nm,w2_nm"
    with np.load(tmp_path / "full.npz") as d:
        assert d["w_nm"].shape == (3, len(d["time_us"]))
        assert np.allclose(np.diff(d["time_us"]), 0.01)


@pytest.mark.slow
def test_continuation_reproduces_the_uninterrupted_run(sim, tmp_path):
    # the continuation factorises its step matrix at its own t0: equal to Newton's tolerance
    cfg, s = _with(sim, delta_prime=0.1, q_factor=100.0, duration_us=0.15, newton_tol=1e-12)
    full = simulate(cfg, tmp_path / "full", progress=False, sim=s)
    n_first = 19                                     # whole steps: both meet at t0 = 19 Δt
    first_cfg, first = _with(s, duration_us=n_first * s.dt)
    head = simulate(first_cfg, tmp_path / "first", progress=False, sim=first)
    more_cfg, more = _with(s, duration_us=0.15 - n_first * s.dt,
                           initial_run=str(tmp_path / "first.npz"))
    assert more.t0 == pytest.approx(n_first * s.dt, rel=1e-12)
    rest = simulate(more_cfg, tmp_path / "more", progress=False, sim=more)
    assert rest.time_us[0] == pytest.approx(more.t0)
    assert np.allclose(rest.w_nm[:, 0], 1e3 * (s.plate.probe @ head.final_state.x), rtol=1e-12)
    assert rest.final_state.t == pytest.approx(full.final_state.t, rel=1e-12)
    # in the kinetic norm the Newton tolerance is stated in (the light slope and curvature
    # dofs of the Argyris element carry the few steps' Newton errors that the two runs,
    # starting their predictors apart, leave: 1.1e-8 of max |x| there, 6e-11 in this norm)
    norm = lambda z: np.sqrt(s.plate.norm_weights @ (z * z))  # noqa: E731
    for a, b in ((rest.final_state.x, full.final_state.x), (rest.final_state.v, full.final_state.v)):
        assert norm(a - b) < 1e-9 * norm(b)
    # another Γ continues the pump phase where the first run left it
    _, other = _with(s, duration_us=0.1, gamma_rad_per_us=1.01 * s.gamma,
                     initial_run=str(tmp_path / "first.npz"))
    assert other.plate.modulation.phase(other.t0) == pytest.approx(
        s.plate.modulation.phase(other.t0), abs=1e-9)
    from runfiles import read_end_state
    with pytest.raises(ValueError, match="another mesh"):
        read_end_state(str(tmp_path / "first.npz"), "not-this-mesh")
    with pytest.raises(ValueError, match="not a readable"):
        (tmp_path / "junk.npz").write_text("not a zip")
        read_end_state(str(tmp_path / "junk.npz"), s.trimesh.key)


def test_config_validation():
    with pytest.raises(ValueError, match="duration_us"):
        SimulationConfig(duration_us=-1)
    with pytest.raises(ValueError, match="unknown configuration keys"):
        SimulationConfig.from_dict({"bogus": 1})


@pytest.mark.slow
def test_coarse_delta_prime_01_grows_saturates_and_ends_chiral(sim, tmp_path):
    # newton_tol 1e-5: 2.84 iterations a step against 3.60 at 1e-6 (the first 2 µs), far
    # inside what is asserted
    cfg, s = _with(sim, delta_prime=0.1, q_factor=100.0, initial="ccw", initial_amplitude_nm=0.5,
                   duration_us=16.0, steps_per_period=20, frequency_correction=True,
                   newton_tol=1e-5)
    r = simulate(cfg, tmp_path / "run", progress=False, sim=s)
    res = r.meta["results"]
    assert r.meta["status"] == "completed"
    amp = res["steady_amplitude_nm"]
    assert amp is not None and min(amp) > 3 * cfg.initial_amplitude_nm     # it grew and settled
    assert np.allclose(res["phase_steps_rad"], -2 * np.pi / 3, atol=0.05)  # the ccw state
    # the sampled maxima (the paper's protocol at 0.01 µs) read low
    assert all(sa <= a for sa, a in zip(res["steady_amplitude_sampled_nm"], amp))


@pytest.mark.slow
def test_a_run_that_blows_up_ends_failed_with_its_partial_trace(sim, tmp_path):
    """A start far beyond the plate's range (0.9 µm) fails with status ``failed``; the run
    files are still written, with the samples up to the failure."""
    cfg, s = _with(sim, delta_prime=0.1, q_factor=100.0, initial="ccw", duration_us=0.05,
                   initial_amplitude_nm=900.0)
    r = simulate(cfg, tmp_path / "run", progress=False, sim=s)
    assert r.meta["status"] == "failed" and r.meta["message"]
    assert r.meta["results"]["end_state"] is None and r.meta["results"]["steady_amplitude_nm"] is None
    saved = json.loads((tmp_path / "run.json").read_text())
    assert saved["status"] == "failed" and len(r.time_us) >= 1


def test_a_checkpoint_of_another_configuration_is_refused(sim, tmp_path):
    from runfiles import RunFileError
    from runfiles.checkpoint import save_checkpoint
    cfg, s = _with(sim, delta_prime=0.1, q_factor=100.0, duration_us=0.05)
    save_checkpoint(tmp_path / "run.ckpt.npz", cfg.replace(delta_prime=0.2).key(),
                    {"t": 0.0, "x": np.zeros(3), "v": np.zeros(3), "a": np.zeros(3),
                     "step": 0, "w_out": np.zeros(1)})
    with pytest.raises(RunFileError, match="another configuration"):
        simulate(cfg, tmp_path / "run", resume=True, progress=False, sim=s)


@pytest.mark.parametrize("asked, prewarped", [(1, 1), (2, 3), (3, 3)])
def test_prewarping_never_cuts_the_degenerate_pair(sim, asked, prewarped):
    """Asked to prewarp the lowest 2 modes, it prewarps 3: the pair (1, 2) is degenerate and
    must ring at one frequency (equal factors c_1 = c_2)."""
    _, s = _with(sim, prewarp_modes=asked)
    assert len(s.correction.c) == prewarped
    if prewarped == 3:
        assert s.correction.c[1] == pytest.approx(s.correction.c[2], rel=1e-9)


@pytest.mark.slow
def test_a_large_start_completes_on_the_exact_tangent(sim):
    """20 nm at δ′ = 0.2 (six times the steady amplitude) at the default step: the frozen
    linear matrix diverges there; the exact condensed tangent carries it."""
    cfg, s = _with(sim, delta_prime=0.2, q_factor=100.0, initial="ccw", initial_amplitude_nm=20.0,
                   duration_us=0.08, steps_per_period=100, prewarp_modes=40,
                   frequency_correction=True, newton_tol=1e-6)
    r = simulate(cfg, progress=False, sim=s)
    assert r.meta["status"] == "completed", r.meta["message"]
    assert r.meta["newton"]["factorizations"] > 1
    assert 15 < np.abs(r.w_nm).max() < 25
