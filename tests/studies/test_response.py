"""``chiral-plates response``: its CSV, PNG and JSON contract, and the modal plate's
response at δ′ = 0 against the sum over its modes (docs/response.md)."""
import csv
import json

import numpy as np
import pytest


def test_the_ring_response_writes_its_contract(tmp_path, cli_here):
    r = cli_here("response", "--model", "trimer", "--state", "zero", "--delta-prime", "0.015",
                 "--epsilon", "0.01", "--drive-region", "1", "--from-omega", "1.9",
                 "--to-omega", "2.1", "--points", "50", "--thermal-energy", "1e-6", "-o", "R",
                 "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    with open(tmp_path / "R.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 50 and (tmp_path / "R.png").stat().st_size > 0
    for key in ("omega", "S_01_db", "phase_21_rad", "isolation_01_db", "isolation_21_db",
                "psd_0", "psd_2", "sideband_11_db", "sideband_11_order"):
        assert key in rows[0]
    assert out["stable"] and out["state"] == "zero" and out["sidebands"][0] == -8
    iso = [float(row["isolation_01_db"]) for row in rows]
    at = out["peak_isolation_at"]
    assert abs(out["peak_isolation_db"]) >= max(abs(x) for x in iso) - 1e-9
    assert 1.9 <= at["omega"] <= 2.1 and {at["target"], at["source"]} <= {0, 1, 2}


@pytest.mark.slow
def test_the_unpumped_modal_plate_is_its_modal_sum_and_reciprocal():
    from dynamics.hill import HillSystem
    from fem.modal import modal_model

    model = modal_model("coarse", 0.0)
    ports = model.ports()
    w = np.linspace(53.0, 57.0, 21)
    system = HillSystem.about(model, 4 * np.pi / model.gamma, None, 0.0, 4)
    g = system.response(w, ports.loads, ports.readout).direct
    # Σ_k r φ_k φ_kᵀ b / (Ω_k² − ω² + iω c_k): the damping is diagonal in the modes
    om2, c = np.diag(model.k0), np.diag(model.c)
    assert np.abs(model.k0 - np.diag(om2)).max() < 1e-9 * om2.max()
    exact = np.einsum("jk,pk,ki->pji", ports.readout,
                      1 / (om2[None] - w[:, None] ** 2 + 1j * w[:, None] * c[None]), ports.loads)
    assert np.abs(g - exact).max() <= 1e-8 * np.abs(exact).max()
    assert np.abs(g - g.transpose(0, 2, 1)).max() <= 1e-10 * np.abs(g).max()
