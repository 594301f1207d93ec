"""What moves the trimer's linear spectrum: the logarithmic sensitivity of ω0, ω1/ω0 and
ω3/ω0 (the paper's three eigen numbers, Fig. comsol(b)) to each input of its Table
tab:parameters and its geometry (side, hole side), by central differences of ±``step``
on ``paper``'s grading; and the change of each input alone that would bring this
project's converged ω1/ω0 to the paper's 1.04297. The inputs that move ω1/ω0 do so
through bending: the clamped edges' boundary layer ℓ = √(D/N0) (a pure membrane's
spectrum is the geometry's alone). Beside them, the pattern a coarse ungraded mesh of P2
membrane elements (the paper's element family, ~2500 triangles like its 2490) gives the
same three numbers. One JSON line last (docs/reproduce.md).

    python benchmarks/omega_sensitivity.py [--step 0.02]
"""
import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from studies.report import PAPER  # noqa: E402  the paper's numbers have one home

MATERIAL = ("thickness_nm", "youngs_modulus_pa", "poisson_ratio", "density_kg_per_m3")


def spectrum(side_um=16.5, hole_side_um=3.0, sigma0_pa=1e7, **material) -> dict:
    """ω0, ω1/ω0, ω3/ω0 of the clamped prestressed trimer (``paper``'s grading)."""
    from fem import Material, Prestress, eigen_study
    from meshes import load_mesh
    from meshes.generate import PRESETS
    from meshes.geometry import RingGeometry
    from meshes.io import generate_mesh

    if (side_um, hole_side_um) == (16.5, 3.0):
        tm = load_mesh("paper")
    else:
        geometry = RingGeometry(side_um=side_um, hole_side_um=hole_side_um)
        tm = generate_mesh(replace(PRESETS["paper"], geometry=geometry))
    w = eigen_study(tm, n=6, material=Material(**material),
                    prestress=Prestress(sigma0_pa=sigma0_pa)).omega_rad_per_us
    return {"omega0": float(w[0]), "omega1_over_omega0": float(w[1] / w[0]),
            "omega3_over_omega0": float(w[3] / w[0])}


def p2_membrane(mesh, n: int = 6) -> np.ndarray:
    """ω of the tension-only membrane (P2 Lagrange, w = 0 on the edges: the element family
    of the paper's shell) on a scikit-fem ``mesh``."""
    from scipy.sparse.linalg import eigsh
    from skfem import Basis, BilinearForm, ElementTriP2
    from skfem.helpers import dot, grad

    from fem import Material, Prestress

    mat = Material()
    b = Basis(mesh, ElementTriP2())
    k = BilinearForm(lambda u, v, w: dot(grad(u), grad(v))).assemble(b) * \
        Prestress().base_tension(mat)
    m = BilinearForm(lambda u, v, w: u * v).assemble(b) * mat.areal_density
    free = b.complement_dofs(b.get_dofs().all())
    lam = eigsh(k[free][:, free], k=n, M=m[free][:, free], sigma=0, return_eigenvectors=False)
    return np.sqrt(np.sort(lam))


def coarse_discretization(size_um: float = 0.33) -> dict:
    """The error pattern of a coarse, ungraded mesh (``size_um`` everywhere: ~2500
    triangles, the paper's 2490) of P2 membrane elements against the same elements on
    ``paper`` refined twice: relative errors of ω0, ω1/ω0, ω3/ω0."""
    from meshes import load_mesh
    from meshes.generate import MeshSpec
    from meshes.io import generate_mesh

    ref = p2_membrane(load_mesh("paper").mesh.refined(2))
    tm = generate_mesh(MeshSpec(h_bulk_um=size_um, h_edge_um=size_um, h_corner_um=size_um))
    w = p2_membrane(tm.mesh)
    return {"triangles": int(tm.mesh.t.shape[1]), "omega0": float(w[0] / ref[0] - 1),
            "omega1_over_omega0": float((w[1] / w[0]) / (ref[1] / ref[0]) - 1),
            "omega3_over_omega0": float((w[3] / w[0]) / (ref[3] / ref[0]) - 1)}


def main() -> None:
    from fem import Material

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--step", type=float, default=0.02, help="relative step of each input")
    args = ap.parse_args()
    t0 = time.perf_counter()
    base_material = Material()
    inputs = {**{k: getattr(base_material, k) for k in MATERIAL},
              "sigma0_pa": 1e7, "side_um": 16.5, "hole_side_um": 3.0}
    base = spectrum()
    target = PAPER["omega1_over_omega0"]
    rows = {}
    for name, value in inputs.items():
        up = spectrum(**{name: value * (1 + args.step)})
        down = spectrum(**{name: value * (1 - args.step)})
        d = {k: (np.log(up[k]) - np.log(down[k])) / (np.log1p(args.step) - np.log1p(-args.step))
             for k in base}
        # the relative change of this input alone that moves ω1/ω0 to the paper's
        need = np.log(target / base["omega1_over_omega0"]) / d["omega1_over_omega0"] \
            if abs(d["omega1_over_omega0"]) > 1e-9 else None
        rows[name] = {"value": value, "dln_omega0": d["omega0"],
                      "dln_omega1_over_omega0": d["omega1_over_omega0"],
                      "dln_omega3_over_omega0": d["omega3_over_omega0"],
                      "relative_change_to_paper_ratio": None if need is None else float(np.expm1(need))}
        print(f"{name:20s} " + " ".join(f"{k} {v:+.4g}" for k, v in rows[name].items()
                                        if isinstance(v, float)), file=sys.stderr, flush=True)
    paper_vs_here = {"omega0": PAPER["omega0_rad_per_us"] / base["omega0"] - 1,
                     "omega1_over_omega0": target / base["omega1_over_omega0"] - 1,
                     "omega3_over_omega0": PAPER["omega3_rad_per_us"] / PAPER["omega0_rad_per_us"]
                     / base["omega3_over_omega0"] - 1}
    coarse = coarse_discretization()
    print(f"paper against here: {paper_vs_here}\ncoarse P2 mesh: {coarse}", file=sys.stderr)
    print(json.dumps({"benchmark": "omega_sensitivity", "mesh": "paper", "step": args.step,
                      "base": base, "paper": {k: PAPER[k] for k in (
                          "omega0_rad_per_us", "omega1_over_omega0", "omega3_rad_per_us")},
                      "paper_against_here": paper_vs_here,
                      "coarse_p2_discretization": coarse,
                      "paper_omega3_over_omega0": PAPER["omega3_rad_per_us"] / PAPER["omega0_rad_per_us"],
                      "sensitivities": rows, "wall_s": round(time.perf_counter() - t0, 1)}))


if __name__ == "__main__":
    main()
