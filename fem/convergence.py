"""Mesh-convergence study of the eigenfrequencies.

Every size of a base :class:`meshes.MeshSpec` is scaled by the same factor
``s`` (so the grading shape is kept and h → s·h everywhere); from the last three
meshes of the sequence the observed order p and a Richardson-extrapolated value
follow for each frequency.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from meshes import MeshSpec, generate_mesh

from .eigen import eigen_study
from .material import Material, Prestress

SIZE_FIELDS = ("h_bulk_um", "h_edge_um", "h_corner_um")


def scaled_spec(spec: MeshSpec, s: float) -> MeshSpec:
    """The base spec with every element size multiplied by ``s``."""
    return dataclasses.replace(spec, **{f: getattr(spec, f) * s for f in SIZE_FIELDS})


def observed_order(f1: float, f2: float, f3: float, ratio: float) -> float:
    """Order p from three values on meshes refined by a constant ``ratio`` (> 1)."""
    d12, d23 = f1 - f2, f2 - f3
    if d23 == 0 or d12 / d23 <= 0:
        return float("nan")
    return float(np.log(d12 / d23) / np.log(ratio))


def richardson(f2: float, f3: float, ratio: float, p: float) -> float:
    """Extrapolated limit from the two finest values and the order p."""
    if not np.isfinite(p):
        return float(f3)
    return float(f3 + (f3 - f2) / (ratio ** p - 1))


@dataclass
class ConvergenceTable:
    """Frequencies on a mesh sequence, observed orders and extrapolated values."""

    scales: list
    triangles: list
    dofs: list
    omega: np.ndarray          # (n_meshes, n_modes), rad/µs
    order: np.ndarray          # (n_modes,)
    extrapolated: np.ndarray   # (n_modes,), rad/µs
    ratio: float
    pumped: int = 1            # the pumped doublet's first mode (ω1)

    @property
    def relative_error(self) -> np.ndarray:
        """|ω − ω_extrapolated| / ω_extrapolated for each mesh and mode."""
        return np.abs(self.omega - self.extrapolated) / self.extrapolated

    def to_dict(self) -> dict:
        """The table as JSON (``modes --convergence --json``)."""
        return {"scales": self.scales, "triangles": self.triangles, "dofs": self.dofs,
                "omega_rad_per_us": self.omega.tolist(), "observed_order": self.order.tolist(),
                "extrapolated_omega_rad_per_us": self.extrapolated.tolist(),
                "relative_error": self.relative_error.tolist(), "refinement_ratio": self.ratio,
                "pumped_mode": self.pumped}

    def markdown(self, modes=(0, 1, 3)) -> str:
        """The table as Markdown: ω of the chosen modes and ω1/ω0 (ω1 the pumped
        doublet's) per mesh."""
        head = ("| h scale | triangles | dofs | " + " | ".join(f"ω{i} (rad/µs)" for i in modes)
                + " | ω1/ω0 | max rel. error |")
        rows = [head, "|" + "---|" * (len(modes) + 5)]
        ratio10 = self.omega[:, self.pumped] / self.omega[:, 0]
        for k, s in enumerate(self.scales):
            err = self.relative_error[k, list(modes)].max()
            rows.append(f"| {s:.4g} | {self.triangles[k]} | {self.dofs[k]} | "
                        + " | ".join(f"{self.omega[k, i]:.6f}" for i in modes)
                        + f" | {ratio10[k]:.7f} | {err:.1e} |")
        rows.append("| extrapolated | | | " + " | ".join(f"{self.extrapolated[i]:.6f}" for i in modes)
                    + f" | {self.extrapolated[self.pumped] / self.extrapolated[0]:.7f} | |")
        rows.append("| observed order | | | " + " | ".join(f"{self.order[i]:.2f}" for i in modes)
                    + " | | |")
        return "\n".join(rows)


def convergence_study(base: MeshSpec, scales=(2.0, 1.414, 1.0, 0.707, 0.5), n: int = 4,
                      progress=None, material: Material = Material(),
                      prestress: Prestress = Prestress()) -> ConvergenceTable:
    """Frequencies on the sequence of meshes ``scaled_spec(base, s)`` for ``s`` in ``scales``
    (the plate of ``material`` and ``prestress``).

    ``scales`` must be a geometric sequence (constant ratio) for the observed order.
    """
    scales = [float(s) for s in scales]
    if len(scales) < 3:
        raise ValueError("a convergence study needs at least three meshes")
    ratios = np.array(scales[:-1]) / np.array(scales[1:])
    if not np.allclose(ratios, ratios[0], rtol=1e-2) or ratios[0] <= 1:
        raise ValueError("scales must decrease geometrically (e.g. 2, 1.414, 1, 0.707)")
    omegas, tris, dofs = [], [], []
    for s in scales:
        tm = generate_mesh(scaled_spec(base, s))
        res = eigen_study(tm, n=n, material=material, prestress=prestress)
        omegas.append(res.omega_rad_per_us)
        tris.append(tm.n_triangles)
        dofs.append(res.operators.n_dofs)
        if progress:
            progress(s, tm.n_triangles, res.omega_rad_per_us)
    omega = np.array(omegas)
    r = float(ratios.mean())
    order = np.array([observed_order(*omega[-3:, i], r) for i in range(omega.shape[1])])
    extrap = np.array([richardson(omega[-2, i], omega[-1, i], r, order[i])
                       for i in range(omega.shape[1])])
    pumped = res.pumped[0] if res.pumped is not None else 1
    return ConvergenceTable(scales, tris, dofs, omega, order, extrap, r, pumped)
