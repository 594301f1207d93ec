"""The ``chiral-plates`` command line (thin: every subcommand calls the packages).

Bad input ends with one line on stderr and exit code 2, never a traceback.
With ``--json`` the last line printed is one JSON object.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path


class UsageError(Exception):
    """Bad input from the command line: reported in one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors: one line, exit 2
        self.exit(2, f"{self.prog}: error: {message}\n")


def _emit(payload: dict, as_json: bool, human: str) -> None:
    if as_json:
        print(json.dumps(payload))
    else:
        print(human)


# --- mesh ----------------------------------------------------------------
def _mesh_spec_from_args(args):
    from meshes import PRESETS, MeshSpec, TrimerGeometry

    base = PRESETS[args.preset] if args.preset else MeshSpec()
    geometry = TrimerGeometry(args.side_um if args.side_um is not None else base.geometry.side_um,
                              args.hole_side_um if args.hole_side_um is not None
                              else base.geometry.hole_side_um)
    fields = {k: getattr(args, k) for k in ("h_bulk_um", "h_edge_um", "edge_slope",
                                            "h_corner_um", "corner_slope")
              if getattr(args, k) is not None}
    import dataclasses
    return dataclasses.replace(base, geometry=geometry, **fields)


def cmd_mesh(args) -> int:
    from meshes import PRESETS, generate_mesh, preset_path, save_mesh

    written = []
    if args.all_presets:
        for name in PRESETS:
            tm = generate_mesh(name)
            written.append((str(save_mesh(tm, preset_path(name))), tm.n_triangles))
    else:
        if not args.output:
            raise UsageError("give -o PATH (or --all-presets to regenerate the committed presets)")
        spec = _mesh_spec_from_args(args)
        tm = generate_mesh(spec)
        tm.name = Path(args.output).stem
        written.append((str(save_mesh(tm, args.output)), tm.n_triangles))
    payload = {"files": [w[0] for w in written], "triangles": [w[1] for w in written]}
    _emit(payload, args.json, "\n".join(f"wrote {f} ({n} triangles)" for f, n in written))
    return 0


# --- modes ---------------------------------------------------------------
def cmd_modes(args) -> int:
    from fem import Material, Prestress, eigen_study
    from meshes import PRESETS, load_mesh

    if args.n < 3:
        raise UsageError(f"--n must be at least 3 (got {args.n})")
    t0 = time.perf_counter()
    material = Material(args.thickness_nm, args.youngs_modulus_pa, args.poisson_ratio,
                        args.density_kg_per_m3)
    prestress = Prestress(args.sigma0_pa)
    if args.convergence:
        from fem.convergence import convergence_study

        base = PRESETS[args.mesh] if args.mesh in PRESETS else PRESETS["paper"]
        table = convergence_study(base, scales=args.scales, n=max(args.n, 4),
                                  progress=None if args.json else
                                  lambda s, n, w: print(f"  scale {s:.4g}: {n} triangles, "
                                                        f"ω0 = {w[0]:.6f} rad/µs", flush=True))
        payload = table.to_dict()
        payload["wall_s"] = time.perf_counter() - t0
        _emit(payload, args.json, table.markdown())
        return 0
    tm = load_mesh(args.mesh)
    result = eigen_study(tm, n=args.n, material=material, prestress=prestress)
    files = []
    if args.export:
        from fem.export import write_modes
        files.append(str(write_modes(result, args.export)))
    if args.png:
        from fem.export import plot_modes
        files.append(str(plot_modes(result, args.png)))
    payload = result.summary()
    payload.update(files=files, wall_s=time.perf_counter() - t0)
    lines = [f"mesh {tm.name}: {tm.n_triangles} triangles, {result.operators.n_dofs} Argyris dofs",
             " i   omega (rad/us)    f (MHz)"]
    lines += [f"{i:2d}   {w:14.6f}  {f:10.6f}" for i, (w, f) in
              enumerate(zip(result.omega_rad_per_us, result.f_MHz))]
    lines.append(f"omega1/omega0 = {payload['omega1_over_omega0']:.7f}, "
                 f"degenerate split (w2-w1)/w1 = {result.degenerate_split:.2e}")
    lines += [f"wrote {f}" for f in files]
    _emit(payload, args.json, "\n".join(lines))
    return 0


# --- simulate ------------------------------------------------------------------
_SIM_FLAGS = {  # CLI flag → SimulationConfig field
    "mesh": "mesh", "delta_prime": "delta_prime", "duration_us": "duration_us",
    "q_factor": "q_factor", "prestress": "prestress_model", "method": "method",
    "rho_inf": "rho_inf", "steps_per_period": "steps_per_period", "initial": "initial",
    "initial_amplitude_nm": "initial_amplitude_nm", "initial_rotation_deg": "initial_rotation_deg",
    "output_interval_us": "output_interval_us", "gamma_rad_per_us": "gamma_rad_per_us",
    "checkpoint_interval_us": "checkpoint_interval_us", "sigma0_pa": "sigma0_pa",
    "snapshot_interval_us": "snapshot_interval_us", "initial_run": "initial_run",
}


def simulation_config(args):
    """A SimulationConfig from --config TOML (same keys as the flags) overridden by flags."""
    from fem.transient import SimulationConfig

    values = {}
    if args.config:
        import tomllib
        try:
            raw = tomllib.loads(Path(args.config).read_text())
        except FileNotFoundError:
            raise UsageError(f"no config file '{args.config}'") from None
        except tomllib.TOMLDecodeError as exc:
            raise UsageError(f"{args.config}: {exc}") from None
        for k, v in raw.items():
            key = k.replace("-", "_")
            if key not in _SIM_FLAGS and key not in ("frequency_correction", "nonlinear"):
                raise UsageError(f"{args.config}: unknown key '{k}'")
            values[_SIM_FLAGS.get(key, key)] = v
    for flag, fieldname in _SIM_FLAGS.items():
        v = getattr(args, flag, None)
        if v is not None:
            values[fieldname] = v
    if args.no_frequency_correction:
        values["frequency_correction"] = False
    if args.linear:
        values["nonlinear"] = False
    for required in ("delta_prime", "duration_us"):
        if required not in values:
            raise UsageError(f"--{required.replace('_', '-')} is required (or set it in --config)")
    return SimulationConfig.from_dict(values)


def cmd_simulate(args) -> int:
    from fem.transient import simulate

    cfg = simulation_config(args)
    if args.model == "modal":
        from fem.modal import simulate_modal
        result = simulate_modal(cfg, args.output, n_modes=args.modes, progress=not args.quiet)
    else:
        result = simulate(cfg, args.output, resume=args.resume, progress=not args.quiet)
    meta = result.meta
    out = dict(meta["results"])
    out.update(status=meta["status"], message=meta["message"],
               omega0_rad_per_us=meta["omega0_rad_per_us"],
               omega1_rad_per_us=meta["omega1_rad_per_us"],
               gamma_rad_per_us=meta["gamma_rad_per_us"], steps=meta["steps"],
               wall_s=meta["wall_s"], files=meta.get("files", []), model=args.model,
               effective_modulation=meta["effective_modulation"])
    human = (f"{meta['status']}: steady amplitude {out['steady_amplitude_nm']} nm, phase steps "
             f"{out['phase_steps_rad']} rad ({meta['steps']} steps, {meta['wall_s']:.1f} s)"
             + (f"\n{meta['message']}" if meta["message"] else ""))
    _emit(out, args.json, human)
    return 0 if meta["status"] == "completed" else 1


def cmd_modal_parameters(args) -> int:
    from fem.modal import discrete_parameters
    from fem.transient import Simulation, SimulationConfig

    cfg = SimulationConfig(mesh=args.mesh, q_factor=args.q_factor, prestress_model=args.prestress,
                           frequency_correction=False)
    out = discrete_parameters(Simulation(cfg))
    out["mesh"] = args.mesh
    _emit(out, args.json, "\n".join(f"{k:32s} {v}" for k, v in out.items()))
    return 0


# --- trimer (discrete model) ----------------------------------------------
def _trimer_params(args):
    from reduced.model import TrimerParams

    return TrimerParams(epsilon=args.epsilon, delta=args.delta, k=args.k, gamma=args.gamma,
                        alpha=args.alpha, n=args.n)


def _finite_or_none(x):
    import math

    return None if x is None or not math.isfinite(x) else float(x)


def cmd_trimer_fixed_point(args) -> int:
    from reduced.averaging import fixed_point_summary

    out = fixed_point_summary(_trimer_params(args))
    human = "\n".join(f"{k:18s} {v}" for k, v in out.items() if k != "params")
    _emit(out, args.json, human)
    return 0


def cmd_trimer_trajectory(args) -> int:
    import numpy as np

    from reduced.averaging import fixed_point_amplitude, fixed_point_phase
    from reduced.model import chiral_state
    from reduced.trajectory import initial_state, trajectory

    p = _trimer_params(args)
    if args.t_end <= 0:
        raise UsageError(f"--t-end must be positive (got {args.t_end})")
    if args.initial == "chiral":
        r = fixed_point_amplitude(p)
        if not np.isfinite(r):
            raise UsageError("no chiral fixed point at these parameters for --initial chiral")
        y0 = chiral_state(args.initial_norm * r, fixed_point_phase(p), p)
    else:
        y0 = initial_state(p, args.initial, args.initial_norm,
                           np.random.default_rng(args.seed))
    t0 = time.perf_counter()
    tr = trajectory(p, y0, t_end=args.t_end, dt=args.dt, window=args.window)
    out = tr.summary()
    out["wall_s"] = time.perf_counter() - t0
    if args.output:
        from meshes.io import atomic_write
        header = "t," + ",".join(f"x{j}" for j in range(p.n)) + "," + ",".join(
            f"v{j}" for j in range(p.n))
        atomic_write(Path(args.output), lambda tmp: np.savetxt(
            tmp, np.column_stack([tr.t, tr.y.T]), delimiter=",", header=header, comments=""))
        out["files"] = [args.output]
    human = (f"steady amplitude {np.round(tr.steady_amplitude, 6).tolist()} (r* = "
             f"{out['r_star']}), delta_phi_max = {tr.delta_phi_max:.3g} rad")
    _emit(out, args.json, human)
    return 0


def cmd_trimer_floquet(args) -> int:
    import numpy as np

    from reduced.averaging import growth_rate
    from reduced.floquet import floquet

    p = _trimer_params(args)
    res = floquet(p)
    out = {"abs_multipliers": np.abs(res.multipliers).tolist(),
           "multipliers_re": res.multipliers.real.tolist(),
           "multipliers_im": res.multipliers.imag.tolist(),
           "max_abs_multiplier": res.max_abs_multiplier,
           "growth_rate_floquet": float(res.growth_rates[0]),
           "growth_rate_averaging": growth_rate(p), "period": res.period,
           "params": p.to_dict()}
    _emit(out, args.json, "\n".join(f"|rho| = {a:.8f}" for a in out["abs_multipliers"]))
    return 0


def cmd_trimer_period(args) -> int:
    import numpy as np

    from reduced import conserved as cq
    from reduced.model import chiral_state

    p = _trimer_params(args)
    if p.epsilon != 0 or p.delta_gamma != 0:
        raise UsageError("periods are defined for the undamped resonant trimer: --epsilon 0, no --gamma")
    if args.r0 <= 0:
        raise UsageError(f"--r0 must be positive (got {args.r0})")
    C = float(cq.conserved_quantity(args.r0, args.c0, p))
    out = {"C": C, "orbit": "closed" if C < 0 else "open" if C > 0 else "separatrix",
           "T_elliptic": _finite_or_none(cq.period_elliptic(C, p)),
           "T_quadrature": _finite_or_none(cq.period_quadrature(C, p)),
           "T_linear": cq.linear_period(p)}
    if args.numerical:
        from reduced.ensemble import integrate_ensemble, uniform_times

        t_end = 5 * (out["T_quadrature"] or 1000.0)
        t = uniform_times(0.0, t_end, 0.1)
        res = integrate_ensemble(chiral_state(args.r0, args.c0, p)[None], p, (0.0, t_end), t,
                                 rtol=1e-7, atol=1e-10)
        cutoff = min(0.5 * p.omega, 4 * 2 * np.pi / (out["T_quadrature"] or 1000.0))
        out["T_extracted"] = _finite_or_none(cq.extracted_period(t, res.y[0, 0], cutoff))
    _emit(out, args.json, "\n".join(f"{k:13s} {v}" for k, v in out.items()))
    return 0


def cmd_trimer_basin(args) -> int:
    from reduced.basin import BasinSettings, basin_radius

    p = _trimer_params(args)
    s = BasinSettings(n_points=args.points, t_end=args.t_end, seed=args.seed)
    t0 = time.perf_counter()
    res = basin_radius(p, s, progress=None if args.json else
                       lambda n, m, pp, f: print(f"  step {n}/{m}: p = {pp:.5f} -> "
                                                 f"{'all converge' if f == 0 else 'some escape'}",
                                                 flush=True))
    out = {"p_basin": res.p_basin, "evaluations": res.evaluations, "n_points": args.points,
           "seed": args.seed, "wall_s": time.perf_counter() - t0, "params": p.to_dict()}
    _emit(out, args.json, f"p_basin = {res.p_basin:.4f}")
    return 0


def cmd_trimer_sweep(args) -> int:
    import numpy as np

    from reduced.averaging import fixed_point_amplitude
    from reduced.trajectory import sweep_steady_amplitudes

    base = _trimer_params(args)
    if args.values:
        values = args.values
    elif args.range:
        lo, hi, num = args.range
        values = np.linspace(lo, hi, int(num)).tolist()
    else:
        raise UsageError("give --values V ... or --range LO HI N")
    plist = [base.with_(**{args.param: float(v)}) for v in values]
    t0 = time.perf_counter()
    amp, dphi = sweep_steady_amplitudes(plist, t_end=args.t_end, window=args.window)
    out = {"param": args.param, "values": [float(v) for v in values],
           "steady_amplitude": [[_finite_or_none(a) for a in row] for row in amp],
           "r_star": [_finite_or_none(fixed_point_amplitude(q)) for q in plist],
           "delta_phi_max": [_finite_or_none(d) for d in dphi],
           "wall_s": time.perf_counter() - t0}
    human = "\n".join(f"{args.param} = {v:<10.5g} amplitude {np.nanmean(a):.6f}  r* {r}"
                      for v, a, r in zip(values, amp, out["r_star"]))
    _emit(out, args.json, human)
    return 0


def cmd_figures(args) -> int:
    from studies.figures import FIGURES, make_figure

    names = args.names or list(FIGURES)
    for n in names:
        if n not in FIGURES:
            raise UsageError(f"unknown figure '{n}' (one of {', '.join(FIGURES)})")
    out_dir = Path(args.output)
    files = []
    for n in names:
        t0 = time.perf_counter()
        path, _ = make_figure(n, out_dir / f"{n}.png", quick=args.quick)
        files.append(str(path))
        if not args.json:
            print(f"wrote {path} ({time.perf_counter() - t0:.1f} s)", flush=True)
    if args.json:
        print(json.dumps({"files": files}))
    return 0


# --- fit / predict ---------------------------------------------------------
def cmd_fit(args) -> int:
    from fitting import fit_traces, load_traces
    from fitting.traces import TraceError

    try:
        traces = load_traces(args.traces, args.time_unit, args.length_unit)
    except TraceError as exc:
        raise UsageError(str(exc)) from None
    traces = traces.with_frequencies(args.omega0_rad_per_us, args.omega1_rad_per_us)
    windows = {name: tuple(getattr(args, f"{name}_window")) for name in
               ("growth", "ringdown", "converged") if getattr(args, f"{name}_window")}
    t0 = time.perf_counter()
    try:
        result = fit_traces(traces, windows, global_fit=not args.no_global)
    except TraceError as exc:
        raise UsageError(str(exc)) from None
    out = result.to_dict()
    out["wall_s"] = time.perf_counter() - t0
    files = []
    if args.plot:
        from fitting.plot import plot_fit
        files.append(str(plot_fit(result, traces, args.plot)))
    if args.output:
        from meshes.io import atomic_write
        atomic_write(Path(args.output), lambda tmp: Path(tmp).write_text(json.dumps(out, indent=2)))
        files.append(args.output)
    out["files"] = files
    lines = [f"R* = {result.R_star_nm:.6g} nm, omega = {result.omega:.7f}",
             "windows (us): " + ", ".join(f"{k} {v[0]:.3f}-{v[1]:.3f}"
                                          for k, v in result.windows_us.to_dict().items()),
             f"windowed (paper): alpha {out['alpha']:.6g}  delta {out['delta']:.6g}  "
             f"epsilon {out['epsilon']:.6g}"]
    for key in ("global", "global_reduced"):
        if key in out:
            g = out[key]
            lines.append(f"{key:16s}: " + "  ".join(
                f"{n} {g[n]['value']:.6g} ± {g[n]['stderr']:.2g}" for n in ("alpha", "delta", "epsilon"))
                + f"   [{g['model']}]")
    lines += [f"wrote {f}" for f in files]
    _emit(out, args.json, "\n".join(lines))
    return 0


def cmd_predict(args) -> int:
    from fitting import predict_steady_amplitude

    path = Path(args.fit)
    if not path.exists():
        raise UsageError(f"no fit file '{path}'")
    fit = json.loads(path.read_text())
    if args.use == "global":
        if "global" not in fit:
            raise UsageError(f"{path} has no global fit (refit without --no-global or use --use windowed)")
        params = {k: fit["global"][k]["value"] for k in ("alpha", "delta", "epsilon")}
    else:
        params = {k: fit[k] for k in ("alpha", "delta", "epsilon")}
    params["omega"] = fit["omega"]
    ratios = {}
    for name in ("alpha", "delta", "epsilon", "omega"):
        a, b = getattr(args, f"{name}_prime_from"), getattr(args, f"{name}_prime_to")
        if (a is None) != (b is None):
            raise UsageError(f"give both --{name}-prime-from and --{name}-prime-to")
        if a is not None:
            if a <= 0 or b < 0:
                raise UsageError(f"--{name}-prime-from must be positive and -to non-negative")
            ratios[name] = b / a
    if not ratios:
        raise UsageError("nothing changes: give e.g. --delta-prime-from 0.1 --delta-prime-to 0.2")
    out = predict_steady_amplitude(fit["R_star_nm"], params, ratios)
    out.update(ratios=ratios, R_star0_nm=fit["R_star_nm"], fit_used=args.use)
    _emit(out, args.json, f"predicted steady amplitude R* = {out['R_star_nm']:.6g} nm "
                          f"(from {fit['R_star_nm']:.6g} nm, ratio {out['r_star_ratio']:.6f})")
    return 0


def _add_trimer_params(p):
    p.add_argument("--epsilon", type=float, default=0.01, help="damping ε (default 0.01)")
    p.add_argument("--delta", type=float, default=0.1, help="modulation strength δ (default 0.1)")
    p.add_argument("--k", type=float, default=1.0, help="coupling k (default 1)")
    p.add_argument("--gamma", type=float, default=None,
                   help="modulation frequency γ (default: resonance 2ω = 2√(1+3k))")
    p.add_argument("--alpha", type=float, default=1.0, help="cubic coefficient α (default 1)")
    p.add_argument("--n", type=int, default=3, help="oscillators in the ring (odd, default 3)")
    p.add_argument("--json", action="store_true", help="print one JSON line last")


# --- parser --------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="chiral-plates",
                description="Parametrically pumped von Kármán plate trimers and their discrete "
                            "model. Units: µm, µs (frequencies in rad/µs or MHz).")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    m = sub.add_parser("mesh", help="generate meshes with gmsh (presets or custom)",
                       description="Generate a graded, C3v-symmetric trimer mesh with gmsh.")
    m.add_argument("--all-presets", action="store_true",
                   help="regenerate the committed presets under meshes/presets/")
    m.add_argument("--preset", choices=["coarse", "paper", "fine"],
                   help="start from a preset's grading")
    m.add_argument("--side-um", type=float, help="outer triangle side (µm), default 16.5")
    m.add_argument("--hole-side-um", type=float, help="hole side (µm), default 3")
    m.add_argument("--h-bulk-um", type=float, help="element size away from edges (µm)")
    m.add_argument("--h-edge-um", type=float, help="element size at the clamped edges (µm)")
    m.add_argument("--edge-slope", type=float, help="growth of the size per µm from the edges")
    m.add_argument("--h-corner-um", type=float, help="element size at the hole's corners (µm)")
    m.add_argument("--corner-slope", type=float, help="growth of the size per µm from the corners")
    m.add_argument("-o", "--output", help="output mesh file (.vtu, with a .json sidecar)")
    m.add_argument("--json", action="store_true", help="print one JSON line")
    m.set_defaults(func=cmd_mesh)

    e = sub.add_parser("modes", help="prestressed eigenfrequency study",
                       description="Lowest eigenmodes of the clamped, prestressed plate.")
    e.add_argument("--mesh", default="paper", help="coarse, paper, fine, or a mesh file")
    e.add_argument("--n", type=int, default=6, help="number of modes (default 6)")
    e.add_argument("--sigma0-pa", type=float, default=1e7, help="prestress σ0 (Pa)")
    e.add_argument("--thickness-nm", type=float, default=0.345)
    e.add_argument("--youngs-modulus-pa", type=float, default=1e12)
    e.add_argument("--poisson-ratio", type=float, default=0.456)
    e.add_argument("--density-kg-per-m3", type=float, default=1800.0)
    e.add_argument("--export", help="write mode shapes to a .vtu or .xdmf file (ParaView)")
    e.add_argument("--png", help="write a picture of the lowest modes")
    e.add_argument("--convergence", action="store_true",
                   help="mesh-convergence table over a sequence of gradings of --mesh")
    e.add_argument("--scales", type=float, nargs="+", default=[2.0, 1.414, 1.0, 0.707, 0.5],
                   help="size factors of the convergence sequence (geometric)")
    e.add_argument("--json", action="store_true", help="print one JSON line last")
    e.set_defaults(func=cmd_modes)

    sm = sub.add_parser("simulate", help="nonlinear transient of the modulated plate",
                        description="Von Kármán plate pumped by the travelling-wave prestress "
                                    "modulation; centroid traces to RUN.npz/.csv/.json.")
    sm.add_argument("--config", help="TOML file with the same keys as the flags")
    sm.add_argument("--mesh", help="coarse, paper, fine, or a mesh file (default paper)")
    sm.add_argument("--delta-prime", type=float, help="modulation strength δ′")
    sm.add_argument("--duration-us", type=float, help="simulated time (µs)")
    sm.add_argument("--q-factor", type=float, help="Q at ω1 (default 100: α_dM = ω1/Q)")
    sm.add_argument("--prestress", choices=["equilibrated", "prescribed"])
    sm.add_argument("--method", choices=["newmark", "generalized-alpha"])
    sm.add_argument("--rho-inf", type=float, help="generalized-α ρ∞ (default 0.9)")
    sm.add_argument("--steps-per-period", type=int, help="steps per period 2π/ω1 (default 100)")
    sm.add_argument("--no-frequency-correction", action="store_true",
                    help="pump at 2ω1 instead of twice the integrator's discrete ω1")
    sm.add_argument("--gamma-rad-per-us", type=float, help="pump frequency Γ (overrides)")
    sm.add_argument("--initial", help="mode0 … mode5, ccw, cw (default mode1)")
    sm.add_argument("--initial-run", help="continue a previous RUN.npz from its end state, time "
                    "and pump phase (the run spans [t_end, t_end + duration])")
    sm.add_argument("--initial-amplitude-nm", type=float, help="peak of the initial shape (nm)")
    sm.add_argument("--initial-rotation-deg", type=float,
                    help="rotate the start within the degenerate pair")
    sm.add_argument("--output-interval-us", type=float, help="trace sampling (default 0.01 µs)")
    sm.add_argument("--snapshot-interval-us", type=float,
                    help="also write w at the vertices every this many µs to RUN_fields.xdmf "
                         "(+ .h5, a ParaView time series; default 0: none)")
    sm.add_argument("--checkpoint-interval-us", type=float, help="checkpoint spacing (µs)")
    sm.add_argument("--sigma0-pa", type=float, help="base prestress (Pa)")
    sm.add_argument("--linear", action="store_true", help="drop the geometric nonlinearity")
    sm.add_argument("--model", choices=["fem", "modal"], default="fem",
                    help="full finite elements or the modal reduced-order model")
    sm.add_argument("--modes", type=int, default=None, help="modal model: number of modes")
    sm.add_argument("--resume", action="store_true", help="continue from RUN's checkpoint")
    sm.add_argument("--quiet", action="store_true", help="no progress bar (on stderr)")
    sm.add_argument("-o", "--output", required=True, help="output prefix RUN")
    sm.add_argument("--json", action="store_true", help="print one JSON line last")
    sm.set_defaults(func=cmd_simulate)

    mp = sub.add_parser("modal-parameters",
                        help="a-priori discrete-trimer parameters from the FEM operators",
                        description="ω, k, δ per unit δ′, ε and α of the discrete trimer, from "
                                    "localised coordinates of the three lowest modes.")
    mp.add_argument("--mesh", default="paper", help="coarse, paper, fine, or a mesh file")
    mp.add_argument("--q-factor", type=float, default=100.0)
    mp.add_argument("--prestress", choices=["equilibrated", "prescribed"], default="equilibrated")
    mp.add_argument("--json", action="store_true", help="print one JSON line last")
    mp.set_defaults(func=cmd_modal_parameters)

    tr = sub.add_parser("trimer", help="the discrete trimer model (eq:trimereom) and its analyses",
                        description="Discrete trimer: fixed points, trajectories, Floquet, "
                                    "periods, basins, sweeps (dimensionless units).")
    tsub = tr.add_subparsers(dest="trimer_command", required=True, parser_class=_Parser)
    a = tsub.add_parser("fixed-point", help="closed-form steady state and time scales")
    _add_trimer_params(a)
    a.set_defaults(func=cmd_trimer_fixed_point)
    a = tsub.add_parser("trajectory", help="integrate the full trimer")
    _add_trimer_params(a)
    a.add_argument("--t-end", type=float, default=10000.0)
    a.add_argument("--dt", type=float, default=0.05, help="output interval")
    a.add_argument("--window", type=float, default=200.0,
                   help="steady amplitude = max over this final stretch")
    a.add_argument("--initial", choices=["floquet", "random", "chiral"], default="floquet")
    a.add_argument("--initial-norm", type=float, default=0.1,
                   help="norm of the initial state (for chiral: fraction of r*)")
    a.add_argument("--seed", type=int, default=0)
    a.add_argument("-o", "--output", help="write the trajectory to CSV")
    a.set_defaults(func=cmd_trimer_trajectory)
    a = tsub.add_parser("floquet", help="Floquet multipliers of the linearised trimer")
    _add_trimer_params(a)
    a.set_defaults(func=cmd_trimer_floquet)
    a = tsub.add_parser("period", help="amplitude-oscillation period of the undamped trimer")
    _add_trimer_params(a)
    a.add_argument("--r0", type=float, required=True, help="initial amplitude r(0)")
    a.add_argument("--c0", type=float, default=1.5707963267948966, help="initial phase c(0)")
    a.add_argument("--numerical", action="store_true",
                   help="also extract the period from a full trajectory")
    a.set_defaults(func=cmd_trimer_period)
    a = tsub.add_parser("basin", help="basin radius p_basin (binary search, app:basin)")
    _add_trimer_params(a)
    a.add_argument("--points", type=int, default=300)
    a.add_argument("--t-end", type=float, default=2000.0)
    a.add_argument("--seed", type=int, default=0)
    a.set_defaults(func=cmd_trimer_basin)
    a = tsub.add_parser("sweep", help="steady amplitudes over one parameter")
    _add_trimer_params(a)
    a.add_argument("--param", choices=["epsilon", "delta", "k", "gamma", "alpha"], required=True)
    a.add_argument("--values", type=float, nargs="+")
    a.add_argument("--range", type=float, nargs=3, metavar=("LO", "HI", "N"))
    a.add_argument("--t-end", type=float, default=10000.0)
    a.add_argument("--window", type=float, default=200.0)
    a.set_defaults(func=cmd_trimer_sweep)

    ft = sub.add_parser("fit", help="fit the discrete trimer to centroid traces (app:comsolfit)",
                        description="Extract alpha, delta, epsilon (and omega) of the discrete "
                                    "model from three centroid traces: the paper's windowed "
                                    "fits and a global fit of three coupled oscillators.")
    ft.add_argument("traces", help="RUN (.npz/.json of chiral-plates simulate) or a CSV with "
                                   "header time_us,w0_nm,w1_nm,w2_nm")
    ft.add_argument("--omega0-rad-per-us", type=float, help="ω0 (when the file has no metadata)")
    ft.add_argument("--omega1-rad-per-us", type=float, help="ω1 (when the file has no metadata)")
    ft.add_argument("--time-unit", default="us", choices=["us", "ns", "ms", "s"],
                    help="CSV time unit (default us)")
    ft.add_argument("--length-unit", default="nm", choices=["nm", "pm", "um", "m"],
                    help="CSV length unit (default nm)")
    for name in ("growth", "ringdown", "converged"):
        ft.add_argument(f"--{name}-window", type=float, nargs=2, metavar=("T0_US", "T1_US"),
                        help=f"override the automatic {name} window (µs)")
    ft.add_argument("--no-global", action="store_true", help="only the paper's windowed fits")
    ft.add_argument("--plot", help="write a PNG of traces, envelope, windows and fits")
    ft.add_argument("-o", "--output", help="write the fit as JSON (input of predict)")
    ft.add_argument("--json", action="store_true", help="print one JSON line last")
    ft.set_defaults(func=cmd_fit)

    pr = sub.add_parser("predict", help="predict a new steady amplitude from a fit (eq:newFEMfp)",
                        description="Scale the fitted discrete parameters by the ratios of new "
                                    "to old simulation parameters and predict R*.")
    pr.add_argument("fit", help="FIT.json written by chiral-plates fit -o")
    for name in ("delta", "alpha", "epsilon", "omega"):
        pr.add_argument(f"--{name}-prime-from", type=float, help=f"old simulation {name}′")
        pr.add_argument(f"--{name}-prime-to", type=float, help=f"new simulation {name}′")
    pr.add_argument("--use", choices=["global", "windowed"], default="global",
                    help="which fitted parameters to scale (default: the global fit)")
    pr.add_argument("--json", action="store_true", help="print one JSON line last")
    pr.set_defaults(func=cmd_predict)

    f = sub.add_parser("figures", help="the paper's discrete-model figures as PNGs",
                       description="Compute and plot the discrete-model figures of the paper.")
    f.add_argument("names", nargs="*", help="figure names (default: all)")
    f.add_argument("-o", "--output", default="figures", help="output folder")
    f.add_argument("--quick", action="store_true", help="fewer points, shorter runs")
    f.add_argument("--json", action="store_true")
    f.set_defaults(func=cmd_figures)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except UsageError as exc:
        print(f"chiral-plates {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except (ValueError, FileNotFoundError, RuntimeError) as exc:
        # bad geometry, missing files, invalid parameters: one line, no traceback
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"chiral-plates {args.command}: error: {msg}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
