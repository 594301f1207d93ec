"""The full plate's response about its zero state (fem/plate_response.py,
dynamics/hill_band.py): the direct solution at δ′ = 0, reciprocity, Hill's matrix solved
directly at δ′ > 0, and the modal model's noise spectrum."""
import numpy as np
import pytest
from scipy import sparse
from scipy.sparse.linalg import spsolve

from dynamics.hill import HillSystem
from dynamics.linsolve import Factorized
from fem.config import SimulationConfig
from fem.modal import modal_model
from fem.plate_response import plate_ports, zero_state_hill
from fem.simulation import Simulation
from fem.units import BOLTZMANN_FJ_PER_K


def _plate(delta_prime):
    return Simulation(SimulationConfig(mesh="coarse", delta_prime=delta_prime, prewarp_modes=0,
                                       frequency_correction=False))


@pytest.mark.slow
def test_the_unpumped_plate_is_its_direct_solution_and_reciprocal():
    sim = _plate(0.0)
    plate, ports = sim.plate, plate_ports(sim.plate)
    w = np.linspace(sim.omega1 - 1.2, sim.omega1 + 1.2, 41)
    resp, _, record = zero_state_hill(plate).band(w, ports.loads, ports.readout)
    g = resp.direct
    assert record["max_residual"] <= 1e-9
    ops = plate.operators
    for i in (5, 20, 35):
        x = spsolve((ops.k0 - w[i] ** 2 * ops.mass + 1j * w[i] * ops.damping).tocsc(),
                    ports.loads.astype(complex))
        assert np.abs(g[i] - ports.readout @ x).max() <= 1e-8 * np.abs(g[i]).max()
    assert np.abs(g - g.transpose(0, 2, 1)).max() <= 1e-10 * np.abs(g).max()


@pytest.mark.slow
def test_the_pumped_band_is_hills_matrix_solved_and_its_noise_the_modal_models():
    sim = _plate(0.015)
    plate, ports = sim.plate, plate_ports(sim.plate)
    hill = zero_state_hill(plate)
    w = np.linspace(sim.omega1 - 0.6, sim.omega1 + 0.6, 15)
    kt = 300 * BOLTZMANN_FJ_PER_K
    resp, psd, record = hill.band(w, ports.loads, ports.readout, kt)
    assert record["max_residual"] <= 1e-9
    p0, p1, p2 = hill.operators()
    i = 8
    a = p0 + w[i] * p1 + w[i] ** 2 * p2
    big = a.shape[0]
    b = np.zeros((2 * big, 3))
    k = hill.harmonics.index(0) * hill.n
    b[k:k + hill.n] = ports.loads
    real = sparse.bmat([[a.real, -a.imag], [a.imag, a.real]], format="csr")
    xr = Factorized(real, symmetric=False).solve(b)            # Hill's matrix, directly
    x = (xr[:big] + 1j * xr[big:])[k:k + hill.n]
    exact = ports.readout @ x
    assert np.abs(resp.direct[i] - exact).max() <= 1e-8 * np.abs(exact).max()
    # pumped: nonreciprocal by several dB across the doublet
    iso = 20 * np.log10(np.abs(resp.direct[:, 1, 2]) / np.abs(resp.direct[:, 2, 1]))
    assert np.abs(iso).max() > 3
    # the noise is the resonant modes': the 34-mode model's within 3e-4 (its truncation)
    model = modal_model("coarse", 0.015)
    modal = HillSystem.about(model, 4 * np.pi / model.gamma, None, 0.0, 4)
    assert modal.noise_psd(w, kt, model.ports().readout) == pytest.approx(psd, rel=3e-4)
