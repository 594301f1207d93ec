"""``chiral-plates trimer …``: the discrete trimer model (eq:trimereom) and its analyses."""
from __future__ import annotations

import time

from .common import (NON_NEGATIVE, POSITIVE, Parser, UsageError, add_json, check_outputs, emit,
                     finite_or_none, number)

TIME = number(lo=0, lo_open=True, hi=1e7)          # dimensionless times: finite, bounded work


def add_trimer_params(p, with_json: bool = True) -> None:
    """The parameter flags of the discrete model (defaults from :class:`TrimerParams`) on
    ``p`` (a parser or an argument group), and ``--json`` unless ``with_json`` is false."""
    from reduced.model import TrimerParams as T

    p.add_argument("--epsilon", type=NON_NEGATIVE, default=T.epsilon,
                   help=f"damping ε (default {T.epsilon})")
    p.add_argument("--delta", type=NON_NEGATIVE, default=T.delta,
                   help=f"modulation strength δ (default {T.delta})")
    p.add_argument("--k", type=NON_NEGATIVE, default=T.k, help=f"coupling k (default {T.k})")
    p.add_argument("--gamma", type=POSITIVE, default=None,
                   help="modulation frequency γ (default: resonance 2ω = 2√(1+3k))")
    p.add_argument("--alpha", type=POSITIVE, default=T.alpha,
                   help=f"cubic coefficient α (default {T.alpha})")
    p.add_argument("--n", type=number(int, lo=3, hi=101), default=T.n,
                   help=f"oscillators in the ring (odd, default {T.n})")
    if with_json:
        add_json(p)


def trimer_params(args):
    """TrimerParams of the flags."""
    from reduced.model import TrimerParams

    return TrimerParams(epsilon=args.epsilon, delta=args.delta, k=args.k, gamma=args.gamma,
                        alpha=args.alpha, n=args.n)


def register(sub) -> None:
    """Add ``trimer`` and its subcommands."""
    tr = sub.add_parser("trimer", help="the discrete trimer model (eq:trimereom) and its analyses",
                        description="Discrete trimer: fixed points, trajectories, Floquet, "
                                    "periods, basins, sweeps (dimensionless units).")
    tsub = tr.add_subparsers(dest="trimer_command", required=True, parser_class=Parser)
    a = tsub.add_parser("fixed-point", help="closed-form steady state and time scales")
    add_trimer_params(a)
    a.set_defaults(func=run_fixed_point)
    a = tsub.add_parser("trajectory", help="integrate the full trimer")
    add_trimer_params(a)
    a.add_argument("--t-end", type=TIME, default=10000.0)
    a.add_argument("--dt", type=POSITIVE, default=0.05, help="output interval")
    a.add_argument("--window", type=POSITIVE, default=200.0,
                   help="steady amplitude = max over this final stretch")
    a.add_argument("--initial", choices=["floquet", "random", "chiral"], default="floquet")
    a.add_argument("--initial-norm", type=POSITIVE, default=0.1,
                   help="norm of the initial state (for chiral: fraction of r*)")
    a.add_argument("--seed", type=int, default=0,
                   help="seed of the random start and of the thermal noise")
    a.add_argument("--drive", action="append", default=None, metavar="J:FORCE:OMEGA",
                   help="a harmonic force F cos(ωt) on oscillator j (several allowed)")
    a.add_argument("--thermal-energy", type=NON_NEGATIVE, default=0.0,
                   help="k_B T of thermal force noise consistent with ε (the ring's units; "
                        "default 0: none)")
    a.add_argument("-o", "--output", help="write the trajectory to CSV")
    a.set_defaults(func=run_trajectory)
    a = tsub.add_parser("floquet", help="Floquet multipliers of the linearised trimer")
    add_trimer_params(a)
    a.set_defaults(func=run_floquet)
    a = tsub.add_parser("period", help="amplitude-oscillation period of the undamped trimer")
    add_trimer_params(a)
    a.add_argument("--r0", type=POSITIVE, required=True, help="initial amplitude r(0)")
    a.add_argument("--c0", type=number(), default=1.5707963267948966, help="initial phase c(0)")
    a.add_argument("--numerical", action="store_true",
                   help="also extract the period from a full trajectory")
    a.set_defaults(func=run_period)
    a = tsub.add_parser("basin", help="basin radius p_basin (binary search, app:basin)")
    add_trimer_params(a)
    a.add_argument("--points", type=number(int, lo=1, hi=1_000_000), default=300,
                   help="random starts per radius (default 300)")
    a.add_argument("--t-end", type=TIME, default=2000.0)
    a.add_argument("--seed", type=int, default=0)
    a.set_defaults(func=run_basin)
    a = tsub.add_parser("sweep", help="steady amplitudes over one parameter")
    add_trimer_params(a)
    a.add_argument("--param", choices=["epsilon", "delta", "k", "gamma", "alpha"], required=True)
    a.add_argument("--values", type=number(), nargs="+")
    a.add_argument("--range", type=number(), nargs=3, metavar=("LO", "HI", "N"))
    a.add_argument("--t-end", type=TIME, default=10000.0)
    a.add_argument("--window", type=POSITIVE, default=200.0)
    a.set_defaults(func=run_sweep)


def run_fixed_point(args) -> int:
    """Closed forms of the averaged theory."""
    from reduced.averaging import fixed_point_summary

    out = fixed_point_summary(trimer_params(args))
    emit(out, args.json, "\n".join(f"{k:18s} {v}" for k, v in out.items() if k != "params"))
    return 0


def _start(args, p):
    import numpy as np

    from reduced.trajectory import initial_state

    return initial_state(p, args.initial, args.initial_norm, np.random.default_rng(args.seed))


def run_trajectory(args) -> int:
    """One trajectory with the paper's read-outs."""
    import numpy as np

    from reduced.trajectory import trajectory

    p = trimer_params(args)
    check_outputs(args.output)
    if args.dt > args.t_end / 10 or args.window > args.t_end:
        raise UsageError(f"--dt must be at most t_end/10 and --window at most t_end "
                         f"(t_end {args.t_end}, dt {args.dt}, window {args.window})")
    if args.t_end / args.dt > 5e7:
        raise UsageError(f"t_end/dt = {args.t_end / args.dt:.3g} samples: choose a larger --dt")
    from dynamics.drive import Drive

    try:
        drives = [Drive.parse(d) for d in args.drive or []]
    except ValueError as err:
        raise UsageError(f"--drive: {err}") from None
    if any(d.region >= p.n for d in drives):
        raise UsageError(f"--drive: the ring has oscillators 0 … {p.n - 1}")
    y0 = _start(args, p)
    t0 = time.perf_counter()
    tr = trajectory(p, y0, t_end=args.t_end, dt=args.dt, window=args.window, drives=drives,
                    thermal_energy=args.thermal_energy, seed=args.seed)
    out = tr.summary()
    out["wall_s"] = time.perf_counter() - t0
    if args.output:
        from runfiles import atomic_write
        header = "t," + ",".join(f"x{j}" for j in range(p.n)) + "," + ",".join(
            f"v{j}" for j in range(p.n))
        atomic_write(args.output, lambda tmp: np.savetxt(
            tmp, np.column_stack([tr.t, tr.y.T]), delimiter=",", header=header, comments=""))
        out["files"] = [args.output]
    human = (f"steady amplitude {np.round(tr.steady_amplitude, 6).tolist()} (r* = "
             f"{out['r_star']}), delta_phi_max = {tr.delta_phi_max:.3g} rad")
    emit(out, args.json, human)
    return 0


def run_floquet(args) -> int:
    """Floquet multipliers against the averaged growth rate."""
    import numpy as np

    from reduced.averaging import growth_rate
    from reduced.floquet import floquet

    p = trimer_params(args)
    res = floquet(p)
    out = {"abs_multipliers": np.abs(res.multipliers).tolist(),
           "multipliers_re": res.multipliers.real.tolist(),
           "multipliers_im": res.multipliers.imag.tolist(),
           "max_abs_multiplier": res.max_abs_multiplier,
           "growth_rate_floquet": float(res.growth_rates[0]),
           "growth_rate_averaging": growth_rate(p), "period": res.period,
           "params": p.to_dict()}
    emit(out, args.json, "\n".join(f"|rho| = {a:.8f}" for a in out["abs_multipliers"]))
    return 0


def run_period(args) -> int:
    """Period of the amplitude oscillation (app:conserved)."""
    import numpy as np

    from reduced import conserved as cq
    from reduced.model import chiral_state

    p = trimer_params(args)
    if p.epsilon != 0 or p.delta_gamma != 0:
        raise UsageError("periods are defined for the undamped resonant trimer: --epsilon 0, no --gamma")
    C = float(cq.conserved_quantity(args.r0, args.c0, p))
    out = {"C": C, "orbit": "closed" if C < 0 else "open" if C > 0 else "separatrix",
           "T_elliptic": finite_or_none(cq.period_elliptic(C, p)),
           "T_quadrature": finite_or_none(cq.period_quadrature(C, p)),
           "T_linear": cq.linear_period(p)}
    if args.numerical:
        from reduced.ensemble import integrate_ensemble, uniform_times

        t_end = 5 * (out["T_quadrature"] or 1000.0)
        t = uniform_times(0.0, t_end, 0.1)
        res = integrate_ensemble(chiral_state(args.r0, args.c0, p)[None], p, (0.0, t_end), t,
                                 rtol=1e-7, atol=1e-10)
        cutoff = min(0.5 * p.omega, 4 * 2 * np.pi / (out["T_quadrature"] or 1000.0))
        out["T_extracted"] = finite_or_none(cq.extracted_period(t, res.y[0, 0], cutoff))
    emit(out, args.json, "\n".join(f"{k:13s} {v}" for k, v in out.items()))
    return 0


def run_basin(args) -> int:
    """Basin radius by the paper's binary search."""
    from reduced.basin import BasinSettings, basin_radius

    p = trimer_params(args)
    s = BasinSettings(n_points=args.points, t_end=args.t_end, seed=args.seed)
    if s.t_end <= s.window:
        raise UsageError(f"--t-end must exceed the read-out window ({s.window})")
    t0 = time.perf_counter()
    res = basin_radius(p, s, progress=None if args.json else
                       lambda n, m, pp, f: print(f"  step {n}/{m}: p = {pp:.5f} -> "
                                                 f"{'all converge' if f == 0 else 'some escape'}",
                                                 flush=True))
    out = {"p_basin": res.p_basin, "evaluations": res.evaluations, "n_points": args.points,
           "seed": args.seed, "wall_s": time.perf_counter() - t0, "params": p.to_dict()}
    emit(out, args.json, f"p_basin = {res.p_basin:.4f}")
    return 0


def run_sweep(args) -> int:
    """Steady amplitudes over one parameter, each from its Floquet mode."""
    import numpy as np

    from reduced.averaging import fixed_point_amplitude
    from reduced.trajectory import sweep_steady_amplitudes

    base = trimer_params(args)
    if args.values:
        values = args.values
    elif args.range:
        lo, hi, num = args.range
        if num != int(num) or not 1 <= num <= 10_000:
            raise UsageError(f"--range LO HI N: N must be a whole number in [1, 10000], got {num}")
        values = np.linspace(lo, hi, int(num)).tolist()
    else:
        raise UsageError("give --values V ... or --range LO HI N")
    if args.window > args.t_end:
        raise UsageError(f"--window {args.window} exceeds --t-end {args.t_end}")
    plist = [base.with_(**{args.param: float(v)}) for v in values]
    t0 = time.perf_counter()
    amp, dphi = sweep_steady_amplitudes(plist, t_end=args.t_end, window=args.window)
    out = {"param": args.param, "values": [float(v) for v in values],
           "steady_amplitude": [[finite_or_none(a) for a in row] for row in amp],
           "r_star": [finite_or_none(fixed_point_amplitude(q)) for q in plist],
           "delta_phi_max": [finite_or_none(d) for d in dphi],
           "wall_s": time.perf_counter() - t0}
    human = "\n".join(f"{args.param} = {v:<10.5g} amplitude {np.nanmean(a):.6f}  r* {r}"
                      for v, a, r in zip(values, amp, out["r_star"]))
    emit(out, args.json, human)
    return 0
