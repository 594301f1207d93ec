"""``chiral-plates mesh``: graded, C_Nv-symmetric ring meshes (the trimer: N = 3) with gmsh."""
from __future__ import annotations

import dataclasses
from pathlib import Path

from .common import POSITIVE, UsageError, add_json, check_outputs, emit

SPEC_FIELDS = ("h_bulk_um", "h_edge_um", "edge_slope", "h_corner_um", "corner_slope")


def register(sub) -> None:
    """Add the ``mesh`` parser."""
    m = sub.add_parser("mesh", help="generate meshes with gmsh (presets or custom)",
                       description="Generate a graded, C_Nv-symmetric mesh of a ring of N "
                                   "plate resonators (the trimer: N = 3) with gmsh.")
    m.add_argument("--all-presets", action="store_true",
                   help="regenerate the committed presets under meshes/presets/")
    m.add_argument("--preset", choices=["coarse", "paper", "fine"],
                   help="start from a preset's grading")
    m.add_argument("--resonators", type=int, metavar="N",
                   help="number of resonators N ≥ 3 (the outer N-gon's corners), default 3")
    m.add_argument("--side-um", type=POSITIVE, help="outer N-gon side (µm), default 16.5")
    m.add_argument("--hole-side-um", type=POSITIVE, help="hole side (µm), default 3")
    m.add_argument("--h-bulk-um", type=POSITIVE, help="element size away from edges (µm)")
    m.add_argument("--h-edge-um", type=POSITIVE, help="element size at the clamped edges (µm)")
    m.add_argument("--edge-slope", type=POSITIVE, help="growth of the size per µm from the edges")
    m.add_argument("--h-corner-um", type=POSITIVE, help="element size at the hole's corners (µm)")
    m.add_argument("--corner-slope", type=POSITIVE, help="growth of the size per µm from the corners")
    m.add_argument("-o", "--output", help="output mesh file (.vtu, with a .json sidecar)")
    add_json(m)
    m.set_defaults(func=run)


def spec_from_args(args):
    """The MeshSpec of the flags, on top of ``--preset`` (or the defaults)."""
    from meshes import PRESETS, MeshSpec

    base = PRESETS[args.preset] if args.preset else MeshSpec()
    given = {k: getattr(args, k) for k in ("side_um", "hole_side_um", "resonators")
             if getattr(args, k) is not None}
    geometry = dataclasses.replace(base.geometry, **given)
    fields = {k: getattr(args, k) for k in SPEC_FIELDS if getattr(args, k) is not None}
    return dataclasses.replace(base, geometry=geometry, **fields)


def run(args) -> int:
    """Generate and write the mesh(es)."""
    from meshes import PRESETS, generate_mesh, preset_path, save_mesh

    written = []
    if args.all_presets:
        for name in PRESETS:
            tm = generate_mesh(name)
            written.append((str(save_mesh(tm, preset_path(name))), tm.n_triangles))
    else:
        if not args.output:
            raise UsageError("give -o PATH (or --all-presets to regenerate the committed presets)")
        out = Path(args.output)
        if out.is_dir():
            raise UsageError(f"-o {args.output} is a directory: give a file name like "
                             f"{out / 'mesh.vtu'}")
        if out.suffix.lower() not in ("", ".vtu"):
            raise UsageError(f"-o {args.output}: a mesh is written as .vtu (with a .json sidecar)")
        check_outputs(out.with_suffix(".vtu"), out.with_suffix(".json"))
        spec = spec_from_args(args)
        tm = generate_mesh(spec)
        tm.name = Path(args.output).stem
        written.append((str(save_mesh(tm, args.output)), tm.n_triangles))
    payload = {"files": [w[0] for w in written], "triangles": [w[1] for w in written]}
    emit(payload, args.json, "\n".join(f"wrote {f} ({n} triangles)" for f, n in written))
    return 0
