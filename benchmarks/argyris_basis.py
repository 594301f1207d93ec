"""The Argyris basis on a preset: fem/argyris.py (the monomials evaluated once for all 21
basis functions) against scikit-fem's ``ElementGlobal.gbasis`` path (each function
evaluating them again), in the same run, on the same mesh and quadrature (INTORDER).
The arrays must be the same bit for bit. This basis is most of a cold plate build (the
operators and the pointwise gradients each build one). One JSON line last.

    python benchmarks/argyris_basis.py [--presets coarse paper]
"""
import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def per_function_element():
    """ElementTriArgyrisLocal with scikit-fem's own gbasis (the baseline)."""
    import numpy as np
    from skfem.element.element_global import ElementGlobal

    from fem.argyris import ElementTriArgyrisLocal

    class PerFunction(ElementTriArgyrisLocal):
        def gbasis(self, mapping, X, i, tind=None):
            if self.V is None:
                self._pbasis_init(self.maxdeg, self.dim, self.derivatives, self.tensorial_basis)
                self.V = np.linalg.inv(self._eval_dofs(mapping.mesh))
            cells = np.arange(mapping.mesh.t.shape[1]) if tind is None else tind
            center, scale = self._frame(mapping.mesh, cells)
            tail = X.shape[1:] if X.ndim == 2 else X.shape[2:]
            pbasis, self._pbasis = self._pbasis, self._local(center, scale, tail)
            try:
                return ElementGlobal.gbasis(self, mapping, X, i, cells)
            finally:
                self._pbasis = pbasis
    return PerFunction()


def timed_basis(mesh, element):
    """(seconds, basis) of a cell basis of ``element`` on ``mesh`` at INTORDER."""
    from skfem import Basis

    from fem.operators import INTORDER

    t0 = time.perf_counter()
    basis = Basis(mesh, element, intorder=INTORDER)
    return time.perf_counter() - t0, basis


def main():
    import numpy as np

    from fem.argyris import ElementTriArgyrisLocal
    from meshes import load_mesh

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--presets", nargs="+", default=["coarse", "paper"])
    args = ap.parse_args()
    rows = {}
    for name in args.presets:
        mesh = load_mesh(name).mesh
        new_s, new = timed_basis(mesh, ElementTriArgyrisLocal())
        old_s, old = timed_basis(mesh, per_function_element())
        same = all(np.array_equal(getattr(a[0], f), getattr(b[0], f))
                   for a, b in zip(new.basis, old.basis) for f in ("value", "grad", "hess"))
        rows[name] = {"triangles": int(mesh.t.shape[1]), "basis_s": round(new_s, 3),
                      "per_function_s": round(old_s, 3), "speedup": round(old_s / new_s, 2),
                      "identical": bool(same)}
        del new, old
    print(json.dumps({"benchmark": "argyris_basis", "presets": rows}))


if __name__ == "__main__":
    main()
