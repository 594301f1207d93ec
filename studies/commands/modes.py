"""``chiral-plates modes``: the prestressed eigenfrequency study (and its convergence)."""
from __future__ import annotations

import time

from .common import (MATERIAL_FIELDS, POSITIVE, UsageError, add_device, add_json,
                     add_material_flags, check_outputs, emit, given, number)


def register(sub) -> None:
    """Add the ``modes`` parser."""
    e = sub.add_parser("modes", help="prestressed eigenfrequency study",
                       description="Lowest eigenmodes of the clamped, prestressed plate.")
    e.add_argument("--mesh", default=None, help="coarse, paper (default), fine, or a mesh file")
    add_device(e)
    e.add_argument("--n", type=number(int, lo=3, hi=500), default=6,
                   help="number of modes (default 6)")
    add_material_flags(e)
    e.add_argument("--export", help="write mode shapes to a .vtu or .xdmf file (ParaView)")
    e.add_argument("--png", help="write a picture of the lowest modes")
    e.add_argument("--convergence", action="store_true",
                   help="mesh-convergence table over a sequence of gradings of --mesh")
    e.add_argument("--scales", type=POSITIVE, nargs="+", default=[2.0, 1.414, 1.0, 0.707, 0.5],
                   help="size factors of the convergence sequence (geometric)")
    add_json(e)
    e.set_defaults(func=run)


def _convergence(args, t0) -> int:
    from fem import Material, Prestress
    from fem.convergence import convergence_study
    from fem.device import Device
    from meshes import PRESETS

    if args.device:
        base = Device.read(args.device).spec
    else:
        base = PRESETS[args.mesh] if args.mesh in PRESETS else PRESETS["paper"]
    table = convergence_study(base, scales=args.scales, n=max(args.n, 4),
                              material=Material(**args.plate.get("material",
                                                                 given(args, MATERIAL_FIELDS))),
                              prestress=Prestress(**given(args, ("sigma0_pa",))),
                              progress=None if args.json else
                              lambda s, n, w: print(f"  scale {s:.4g}: {n} triangles, "
                                                    f"ω0 = {w[0]:.6f} rad/µs", flush=True))
    payload = table.to_dict()
    payload["wall_s"] = time.perf_counter() - t0
    emit(payload, args.json, table.markdown())
    return 0


def run(args) -> int:
    """The eigen study, its files and its table."""
    from fem import Material, Prestress, eigen_study
    from meshes import load_mesh

    if args.export and not str(args.export).lower().endswith((".vtu", ".xdmf")):
        raise UsageError(f"--export {args.export}: mode shapes are written as .vtu or .xdmf")
    check_outputs(args.export, args.png)
    t0 = time.perf_counter()
    if args.convergence:
        return _convergence(args, t0)
    material = Material(**args.plate.get("material", given(args, MATERIAL_FIELDS)))
    prestress = Prestress(**given(args, ("sigma0_pa",)))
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
    lines.append(f"C_N labels m: {list(result.labels)}")
    if result.pumped is not None:
        i, j = result.pumped
        lines.append(f"pumped doublet m = {result.labels[i]}: modes {i}, {j}; omega1/omega0 = "
                     f"{payload['omega1_over_omega0']:.7f}, degenerate split = "
                     f"{result.degenerate_split:.2e}")
    else:
        lines.append(f"no pumped doublet: an even ring (N = {result.n_regions})")
    lines += [f"wrote {f}" for f in files]
    emit(payload, args.json, "\n".join(lines))
    return 0
