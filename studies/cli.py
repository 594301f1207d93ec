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
    return p


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except UsageError as exc:
        print(f"chiral-plates {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except (ValueError, FileNotFoundError) as exc:
        # bad geometry, missing files, invalid parameters: one line, no traceback
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"chiral-plates {args.command}: error: {msg}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
