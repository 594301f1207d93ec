"""``chiral-plates response``: transmission, nonreciprocity and noise about a steady state
(docs/response.md)."""
from __future__ import annotations

from pathlib import Path

from .common import (NON_NEGATIVE, POSITIVE, UsageError, add_device, add_json, add_modes,
                     check_outputs,
                     emit, number)
from .trimer import add_trimer_params


def register(sub) -> None:
    """Add ``response``."""
    from studies.response import STATES

    r = sub.add_parser("response", help="linear response about a steady state: transmission "
                                        "S_ji in dB, isolation, thermal noise spectra",
                       description="Hill's method about the zero state or an orbit: a weak "
                                   "force at ω on one resonator, the response at every "
                                   "resonator (and its sidebands at ω + nΓ/2); the "
                                   "thermomechanical PSD by fluctuation–dissipation. "
                                   "Writes SPEC.csv and SPEC.png.")
    r.add_argument("--model", choices=["trimer", "modal", "fem"], required=True,
                   help="trimer: the discrete ring (its own units, ω0 = 1); modal: the modal "
                        "plate model; fem: the full plate (about w = 0 every free coordinate, about its harmonic-balance orbit its modes)")
    r.add_argument("--state", choices=STATES, required=True, help="the state linearised about")
    r.add_argument("--delta-prime", type=number(lo=0, hi=1, hi_open=True), required=True,
                   help="modulation strength δ′ (the ring's δ)")
    r.add_argument("--drive-region", type=number(int, lo=0), required=True,
                   help="the driven resonator i (0 … N−1)")
    r.add_argument("--points", type=number(int, lo=2, hi=100_000), default=200,
                   help="drive frequencies (default 200)")
    r.add_argument("--harmonics", type=number(int, lo=0, hi=64), default=None,
                   help="sidebands |n| ≤ H of ω + nΓ/2 kept (default 8; the full plate 4)")
    r.add_argument("-o", "--output", required=True, help="SPEC prefix: SPEC.csv, SPEC.png")
    add_json(r)
    plate = r.add_argument_group("modal plate (--model modal)")
    plate.add_argument("--mesh", default=None, help="coarse, paper (default), fine, or a mesh file")
    add_device(plate)
    add_modes(plate)
    plate.add_argument("--q-factor", type=POSITIVE, default=None, help="Q at ω1 (default 100)")
    plate.add_argument("--gamma-rad-per-us", type=POSITIVE, default=None,
                       help="pump frequency Γ (default 2ω1)")
    plate.add_argument("--from-rad-per-us", type=POSITIVE, default=None, help="lowest ω")
    plate.add_argument("--to-rad-per-us", type=POSITIVE, default=None, help="highest ω")
    plate.add_argument("--temperature-k", type=NON_NEGATIVE, default=0.0,
                       help="temperature (K) of the noise spectra (default 0: none)")
    plate.add_argument("--drive-shape", choices=["centroid", "region"], default="centroid",
                       help="a unit force on region i: a point force at its centroid "
                            "(default) or uniform pressure over the region")
    ring = r.add_argument_group("discrete ring (--model trimer)")
    ring.add_argument("--from-omega", type=POSITIVE, default=None, help="lowest ω (units of Ω)")
    ring.add_argument("--to-omega", type=POSITIVE, default=None, help="highest ω (units of Ω)")
    ring.add_argument("--thermal-energy", type=NON_NEGATIVE, default=0.0,
                      help="k_B T in the ring's units (mass Ω² length²; default 0: no noise)")
    add_trimer_params(ring, with_json=False)
    r.set_defaults(func=run_response)


PLATE_ONLY = ("mesh", "modes", "q_factor", "gamma_rad_per_us", "from_rad_per_us",
              "to_rad_per_us", "temperature_k", "drive_shape")
RING_ONLY = ("from_omega", "to_omega", "thermal_energy", "epsilon", "delta", "k", "gamma",
             "alpha", "n")


def _family(args, branch: str):
    """The orbit family of the arguments' model at δ′ (the chiral one for the zero state:
    its problem carries the model and the period)."""
    if args.model == "trimer":
        from reduced.steady import TrimerFamily, non_chiral_start

        from .trimer import trimer_params

        params = trimer_params(args).with_(delta=args.delta_prime)
        guess = non_chiral_start(params) if branch == "non-chiral" else None
        return TrimerFamily(params, branch=branch, guess=guess)
    from fem.modal import modal_model
    from studies.families import modal_family_on

    model = modal_model(args.mesh, args.delta_prime, args.modes, args.q_factor,
                        args.gamma_rad_per_us, plate=args.plate)
    if branch == "non-chiral":
        return modal_family_on(model, branch)
    from fem.steady import ModalFamily
    from reduction.starts import modal_family

    return modal_family(model) if branch == "chiral" and args.state != "zero" else \
        ModalFamily(model, None, branch="chiral")


def _frequencies(args):
    import numpy as np

    ring = args.model == "trimer"
    lo, hi = (args.from_omega, args.to_omega) if ring else (args.from_rad_per_us,
                                                             args.to_rad_per_us)
    names = ("--from-omega", "--to-omega") if ring else ("--from-rad-per-us", "--to-rad-per-us")
    if lo is None or hi is None:
        raise UsageError(f"{names[0]} and {names[1]} are required for --model {args.model}")
    if not lo < hi:
        raise UsageError(f"{names[0]} {lo} must be below {names[1]} {hi}")
    return np.linspace(lo, hi, args.points)


def _fem_table(args, omegas, thermal):
    """The full plate about its zero state (every free coordinate) or its harmonic-balance
    orbit (on the modal model's modes)."""
    import sys

    from fem.modal import modal_model
    from studies.response import plate_response_table

    if args.drive_shape != "centroid":
        raise UsageError("--drive-shape region is --model modal's (the full plate drives "
                         "the centroids)")
    model = modal_model(args.mesh, args.delta_prime, args.modes, args.q_factor,
                        args.gamma_rad_per_us, plate=args.plate)
    say = None if args.json else (lambda text: print(f"  {text}", file=sys.stderr, flush=True))
    if args.state != "zero":
        from studies.response import plate_orbit_table

        def newton(it, residual, krylov):
            if say:
                say(f"harmonic balance, Newton {it}: relative residual {residual:.2e} "
                    f"({krylov} GMRES iterations)")
        return plate_orbit_table(model, args.state, omegas, args.drive_region, thermal,
                                 8 if args.harmonics is None else args.harmonics, newton,
                                 args.plate)
    return plate_response_table(model, omegas, args.drive_region, thermal,
                                4 if args.harmonics is None else args.harmonics, say)


def run_response(args) -> int:
    """The response study; SPEC.csv, SPEC.png and its JSON."""
    from fem.units import BOLTZMANN_FJ_PER_K
    from studies.response import plot_response, response_table, write_csv

    given = getattr(args, "given", set())
    wrong = [f for f in (PLATE_ONLY if args.model == "trimer" else RING_ONLY) if f in given]
    if wrong or (args.model == "trimer" and getattr(args, "device", None)):
        flags = ", ".join("--" + f.replace("_", "-") for f in wrong) or "--device"
        raise UsageError(f"{flags}: not a flag of --model {args.model}")
    if args.model == "trimer" and "delta" in given:
        raise UsageError("--delta: the ring's δ is --delta-prime here")
    if not args.output.strip():
        raise UsageError("-o: the output prefix is empty")
    paths = Path(f"{args.output}.csv"), Path(f"{args.output}.png")
    check_outputs(*paths)
    omegas = _frequencies(args)
    ring = args.model == "trimer"
    thermal = args.thermal_energy if ring else args.temperature_k * BOLTZMANN_FJ_PER_K
    column = "omega" if ring else "omega_rad_per_us"
    branch = "non-chiral" if args.state == "non-chiral" else "chiral"
    if args.model == "fem":
        table = _fem_table(args, omegas, thermal)
    else:
        table = response_table(_family(args, branch), args.state, omegas, args.drive_region,
                               thermal, 8 if args.harmonics is None else args.harmonics,
                               "oscillator" if ring else args.drive_shape, column,
                               "" if ring else "_nm2_per_rad_per_us")
    write_csv(paths[0], table["rows"])
    plot_response(paths[1], table, column, f"{args.model}, {args.state} state, "
                                           f"δ′ = {args.delta_prime}, drive on {args.drive_region}")
    out = dict(table["summary"], model=args.model, delta_prime=args.delta_prime,
               files=[str(p) for p in paths])
    if not ring:
        out.update(mesh=args.mesh, temperature_k=args.temperature_k)
    at = out["peak_isolation_at"]
    emit(out, args.json, f"{args.state} state ({'stable' if out['stable'] else 'unstable'}): "
                         f"peak isolation {out['peak_isolation_db']:.2f} dB "
                         f"(S_{at['target']}{at['source']} − S_{at['source']}{at['target']}) at "
                         f"{column} = {at[column]:.6g}; wrote {paths[0]}, {paths[1]}")
    return 0
