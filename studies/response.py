"""Linear response about a steady state: transmission between the resonators,
nonreciprocity in dB and the thermomechanical noise spectrum (docs/response.md).

Written against :class:`dynamics.orbits.OrbitFamily` (a shooting family: the discrete
ring or the modal plate) and the model's :class:`dynamics.drive.Ports`; the linear
algebra is Hill's method (:mod:`dynamics.hill`, :mod:`dynamics.hill_band` for the full
plate). Transmission is in dB re the static compliance of the driven resonator of the
unpumped device, G_ii(0) = r_i K0⁻¹ b_i (the full plate's for every plate model).
"""
from __future__ import annotations

import time

import numpy as np

STATES = ("zero", "chiral", "non-chiral")


def _db(x) -> np.ndarray:
    with np.errstate(divide="ignore"):
        return 20 * np.log10(np.abs(x))


def linearised_state(family, state: str, harmonics: int):
    """(Hill system, summary of the state) about ``state`` of ``family``: the zero state
    (its stability by the linear monodromy) or the family's own orbit (``chiral`` or
    ``non-chiral``, solved by shooting)."""
    from dynamics.hill import HillSystem
    from dynamics.periodic import flow

    problem = family.problem()
    if state == "zero":
        model, n = problem.model, problem.n
        _, jac, _, _ = flow(model, np.zeros(2 * n), problem.t0, problem.t0 + problem.period,
                            problem.rtol)
        rho = float(np.abs(np.linalg.eigvals(jac)).max())
        return (HillSystem.about(model, problem.period, None, problem.t0, harmonics),
                {"stable": rho < 1, "floquet_multiplier_abs": rho})
    orbit = family.solve()
    p = orbit.problem
    stable, mu = family.stability(orbit)
    readout = family.readout(orbit).to_dict()
    summary = {"stable": bool(stable), "floquet_multiplier_abs": float(np.abs(mu).max()),
               **{k: v for k, v in readout.items() if k.startswith("amplitude")}}
    return (HillSystem.about(p.model, p.period, lambda t: orbit.sample(t)[: p.n], p.t0,
                             harmonics), summary)


def with_residual(resp, residual: np.ndarray):
    """``resp`` with a constant ``residual`` (n_out × n_in) added to its direct response."""
    from dataclasses import replace

    transfer = resp.transfer.copy()
    transfer[:, resp.sidebands.index(0)] += residual
    return replace(resp, transfer=transfer)


def static_compliance(stiffness: np.ndarray, ports) -> np.ndarray:
    """G_ii(0) = r_i K⁻¹ b_i of each resonator for the linear stiffness K (the mean of
    K(t) at the zero state: the unpumped one): the ring's dB reference (a plate model's
    is the full plate's, :func:`fem.plate_response.static_compliance`)."""
    return np.einsum("in,ni->i", ports.readout, np.linalg.solve(stiffness, ports.loads))


def response_table(family, state: str, omegas, drive_region: int, thermal_energy: float = 0.0,
                   harmonics: int = 8, drive_shape: str = "centroid",
                   frequency_column: str = "omega_rad_per_us",
                   psd_suffix: str = "_nm2_per_rad_per_us") -> dict:
    """The response study of a shooting model: ``rows`` (one per drive frequency, the
    CSV's columns) and the JSON summary (peak isolation and where, the state, the
    reference).

    Parameters
    ----------
    family
        A shooting family (:class:`dynamics.orbits.ShootingFamily`) at the pump of interest.
    state
        ``zero``, ``chiral`` or ``non-chiral``.
    omegas
        The drive frequencies (the model's unit: rad/µs on a plate, Ω on the ring).
    drive_region
        The driven resonator i of the rows' S_ji (every S is computed, for the isolation).
    thermal_energy
        k_B T in the model's energy unit (0: no noise columns).
    """
    from dynamics.hill import periodic_stiffness

    t_wall = time.perf_counter()
    problem = family.problem()
    model = problem.model
    ports = model.ports(drive_shape)
    _check_region(drive_region, ports)
    system, summary = linearised_state(family, state, harmonics)
    k_mean = periodic_stiffness(model, problem.period, None, problem.t0, 2)[0].real
    omegas = np.asarray(omegas, float)
    resp = system.response(omegas, ports.loads, ports.readout)
    psd = system.noise_psd(omegas, thermal_energy, ports.readout) if thermal_energy > 0 \
        else None
    summary.update(state=state, harmonics=harmonics)
    if ports.force_unit == "nN":         # a plate model: the full plate's compliance
        from fem.plate_response import plate_of, residual_flexibility

        full, residual = residual_flexibility(plate_of(model), ports, k_mean)
        resp, reference = with_residual(resp, residual), np.diag(full)
        summary["residual_flexibility"] = True
    else:
        reference = static_compliance(k_mean, ports)
    return tabulate(resp, psd, reference, ports, drive_region, frequency_column, psd_suffix,
                    summary, t_wall)


def plate_response_table(model, omegas, drive_region: int, thermal_energy: float = 0.0,
                         harmonics: int = 4, progress=None) -> dict:
    """:func:`response_table` of the full plate about its zero state (the plate of the
    modal ``model``: its mesh, device, Q and pump), by :mod:`fem.plate_response`; its
    stability from the linear monodromy on the modal model's modes."""
    from dynamics.periodic import flow
    from fem.plate_response import plate_of, plate_ports, static_compliance, zero_state_hill

    t_wall = time.perf_counter()
    plate = plate_of(model)
    ports = plate_ports(plate)
    _check_region(drive_region, ports)
    period = 4 * np.pi / model.gamma
    _, jac, _, _ = flow(model, np.zeros(2 * model.n), 0.0, period, 1e-10)
    rho = float(np.abs(np.linalg.eigvals(jac)).max())
    resp, psd, record = zero_state_hill(plate, harmonics).band(
        omegas, ports.loads, ports.readout, thermal_energy, progress=progress)
    reference = np.diag(static_compliance(plate))
    summary = {"stable": rho < 1, "floquet_multiplier_abs": rho,
               "stability_basis": f"{model.n} modes", "state": "zero",
               "harmonics": harmonics, "band": record}
    return tabulate(resp, psd, reference, ports, drive_region, "omega_rad_per_us",
                    "_nm2_per_rad_per_us", summary, t_wall)


def plate_orbit_table(model, branch: str, omegas, drive_region: int,
                      thermal_energy: float = 0.0, harmonics: int = 8, progress=None,
                      plate_fields: dict | None = None) -> dict:
    """:func:`response_table` of the full plate about its harmonic-balance orbit on
    ``branch`` (:func:`studies.fem_steady.fem_steady`, from the modal ``model``'s orbit),
    linearised on the modal model's modes with the plate's exact condensed tangent and the
    residual flexibility of the modes left out (:func:`fem.plate_response.orbit_hill`)."""
    from fem.plate_response import orbit_hill, residual_flexibility
    from studies.fem_steady import fem_steady

    t_wall = time.perf_counter()
    sim = model.sim.cfg
    steady = fem_steady(sim.mesh, model.delta_prime, branch, None,
                        model.sim.omega1 / model.rayleigh.mass_per_us, model.gamma, model.n,
                        progress, plate=plate_fields)
    orbit = steady.pop("_orbit")
    ports = model.ports()
    _check_region(drive_region, ports)
    full, residual = residual_flexibility(orbit.problem.plate, ports, model.k0)
    system = orbit_hill(orbit, model.phi, harmonics)
    resp = with_residual(system.response(omegas, ports.loads, ports.readout), residual)
    psd = system.noise_psd(omegas, thermal_energy, ports.readout) if thermal_energy > 0 \
        else None
    summary = {"stable": steady["stable"],
               "floquet_multiplier_abs": steady["floquet_multipliers_abs"][0],
               "amplitude_nm": steady["amplitude_nm"], "state": branch,
               "harmonics": harmonics, "harmonic_balance_residual": steady["residual"],
               "linearisation_basis": f"{model.n} modes", "residual_flexibility": True}
    return tabulate(resp, psd, np.diag(full), ports, drive_region,
                    "omega_rad_per_us", "_nm2_per_rad_per_us", summary, t_wall)


def _check_region(drive_region: int, ports) -> None:
    if not 0 <= drive_region < ports.count:
        raise ValueError(f"--drive-region {drive_region}: the device has resonators "
                         f"0 … {ports.count - 1}")


def tabulate(resp, psd, reference, ports, drive_region: int, frequency_column: str,
             psd_suffix: str, summary: dict, t_wall: float) -> dict:
    """The rows and summary of a response (:class:`dynamics.hill.LinearResponse`, the
    PSD or None, the dB reference G_ii(0) of each resonator)."""
    omegas = resp.omega
    direct = resp.direct / reference[None, None, :]           # S_ji re G_ii(0)
    i, n_res = drive_region, ports.count
    rows = {frequency_column: omegas}
    for j in range(n_res):
        rows[f"S_{j}{i}_db"] = _db(direct[:, j, i])
        rows[f"phase_{j}{i}_rad"] = np.angle(direct[:, j, i])
    for j in range(n_res):
        if j != i:
            rows[f"isolation_{j}{i}_db"] = _db(direct[:, j, i]) - _db(direct[:, i, j])
    side = [s for s in resp.sidebands if s != 0]
    if side:
        mags = np.abs(resp.transfer[..., i][:, [resp.sidebands.index(s) for s in side]])
        for j in range(n_res):
            best = mags[:, :, j].argmax(axis=1)
            rows[f"sideband_{j}{i}_db"] = _db(mags[np.arange(len(omegas)), best, j]
                                              / reference[i])
            rows[f"sideband_{j}{i}_order"] = np.array(side)[best]
    if psd is not None:
        for j in range(n_res):
            rows[f"psd_{j}{psd_suffix}"] = psd[:, j]
    iso = _db(direct) - _db(direct.transpose(0, 2, 1))
    p, jj, ii = np.unravel_index(np.nanargmax(np.abs(iso)), iso.shape)
    summary = dict(summary)
    summary.update(
        drive_region=i, drive_shape=ports.drive_shape, sidebands=list(resp.sidebands),
        **{f"reference_compliance_{ports.length_unit}_per_{ports.force_unit}":
           [float(c) for c in reference]},
        peak_isolation_db=float(iso[p, jj, ii]),
        peak_isolation_at={frequency_column: float(omegas[p]), "target": int(jj),
                           "source": int(ii)},
        wall_s=time.perf_counter() - t_wall)
    return {"rows": rows, "summary": summary, "n_resonators": n_res}


def write_csv(path, rows: dict) -> None:
    """The rows as CSV (one line per drive frequency)."""
    from runfiles import atomic_write

    names = list(rows)
    data = np.column_stack([np.asarray(rows[k], float) for k in names])

    def write(tmp):
        np.savetxt(tmp, data, delimiter=",", header=",".join(names), comments="", fmt="%.10g")
    atomic_write(path, write)


def plot_response(path, table: dict, frequency_column: str, title: str) -> None:
    """SPEC.png: |S_ji| and |S_ij| (dB) against ω, the isolation, and the noise spectra."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows, summary = table["rows"], table["summary"]
    i, n = summary["drive_region"], table["n_resonators"]
    w = rows[frequency_column]
    psd = [k for k in rows if k.startswith("psd_")]
    fig, axes = plt.subplots(1, 3 if psd else 2, figsize=(15 if psd else 10, 4.2))
    for j in range(n):
        axes[0].plot(w, rows[f"S_{j}{i}_db"], label=f"S_{j}{i}")
    axes[0].set_ylabel("transmission (dB re static compliance)")
    for j in range(n):
        if j != i:
            axes[1].plot(w, rows[f"isolation_{j}{i}_db"], label=f"S_{j}{i} − S_{i}{j}")
    axes[1].axhline(0, color="0.6", lw=0.8)
    axes[1].set_ylabel("isolation (dB)")
    for k in psd:
        axes[2].semilogy(w, rows[k], label=k.split("_")[1])
    if psd:
        unit = psd[0].split("_", 2)[2:]
        axes[2].set_ylabel("displacement PSD" + (f" ({unit[0].replace('_', ' ')})" if unit
                                                 else ""))
    for ax in axes:
        ax.set_xlabel(frequency_column.replace("_", " "))
        ax.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
