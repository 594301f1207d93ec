"""Mode shapes to files: VTU/XDMF for ParaView (via meshio) and a PNG like Fig. comsol(b)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from runfiles import atomic_write

from .eigen import EigenResult


def _peak_normalised(values: np.ndarray) -> np.ndarray:
    return values / np.max(np.abs(values))


def mode_point_data(result: EigenResult) -> dict:
    """Vertex fields: ``mode_i`` (peak-normalised w) and the chiral modes' amplitude and phase."""
    data = {}
    for i in range(result.modes.shape[1]):
        data[f"mode_{i}"] = _peak_normalised(result.vertex_values(result.modes[:, i]))
    for name, psi in result.chiral_modes.items():
        v = result.vertex_values(psi)
        v = v / np.max(np.abs(v))
        data[f"{name}_real"] = v.real
        data[f"{name}_imag"] = v.imag
        data[f"{name}_amplitude"] = np.abs(v)
        data[f"{name}_phase_rad"] = np.angle(v)
    return data


def write_modes(result: EigenResult, path: str | Path) -> Path:
    """Write the mode shapes to ``path`` (``.vtu`` or ``.xdmf``), with a ``region`` cell field."""
    import meshio

    path = Path(path)
    tm = result.operators.trimesh
    m = tm.mesh
    points = np.column_stack([m.p.T, np.zeros(m.p.shape[1])])
    out = meshio.Mesh(points, [("triangle", m.t.T)], point_data=mode_point_data(result),
                      cell_data={"region": [tm.region]})
    fmt = {".vtu": "vtu", ".xdmf": "xdmf"}.get(path.suffix.lower())
    if fmt is None:
        raise ValueError(f"mode export writes .vtu or .xdmf, not '{path.suffix}'")
    if fmt == "xdmf":  # the XDMF writer puts its heavy data beside the file: no atomic rename
        path.parent.mkdir(parents=True, exist_ok=True)
        meshio.write(path, out, file_format=fmt)
    else:
        atomic_write(path, lambda tmp: meshio.write(tmp, out, file_format=fmt))
    return path


def plot_modes(result: EigenResult, path: str | Path, modes=None) -> Path:
    """PNG of mode shapes with the region cuts (cf. Fig. comsol(b)): by default the
    in-phase mode and the pumped doublet (modes 0, 1, 2 of the trimer)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.tri import Triangulation

    tm = result.operators.trimesh
    m = tm.mesh
    tri = Triangulation(m.p[0], m.p[1], m.t.T)
    g = tm.geometry
    if modes is None:
        modes = (0,) + tuple(result.pumped or (1, 2))
    panels = [(f"mode {i}", result.modes[:, i], result.omega_rad_per_us[i]) for i in modes]
    if result.chiral_modes:
        panels.append(("ccw travelling (phase)", result.chiral_modes["ccw"], None))
    fig, axes = plt.subplots(1, len(panels), figsize=(3.3 * len(panels), 3.4))
    for ax, (title, vec, omega) in zip(axes, panels):
        v = result.vertex_values(vec)
        if np.iscomplexobj(v):
            im = ax.tripcolor(tri, np.angle(v), cmap="twilight", shading="gouraud",
                              vmin=-np.pi, vmax=np.pi)
            label = "phase (rad)"
        else:
            v = _peak_normalised(v)
            im = ax.tripcolor(tri, v, cmap="RdBu_r", shading="gouraud", vmin=-1, vmax=1)
            label = "w / max|w|"
        for a, b in g.cuts:
            ax.plot([a[0], b[0]], [a[1], b[1]], "k-", lw=0.8)
        c = g.region_centroids
        ax.plot(c[:, 0], c[:, 1], "k+", ms=6)
        ax.set_aspect("equal")
        ax.set_axis_off()
        sub = f"\nω = {omega:.4f} rad/µs ({omega / (2 * np.pi):.4f} MHz)" if omega else ""
        ax.set_title(title + sub, fontsize=9)
        fig.colorbar(im, ax=ax, shrink=0.6, label=label)
    what = "trimer plate" if tm.n_regions == 3 else f"ring of {tm.n_regions} resonators"
    fig.suptitle(f"{what}, prestressed modes ({tm.name} mesh, {tm.n_triangles} triangles)",
                 fontsize=10)
    fig.tight_layout()
    path = Path(path)
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=130, format="png"))
    plt.close(fig)
    return path
