"""Field snapshots as an XDMF time series (ParaView), with the heavy data in an .h5.

meshio's ``TimeSeriesWriter`` puts the .h5 in the working directory; this writer puts
it beside the .xdmf (which names it by its base name), so the pair can be written in a
temporary folder and moved into place without changing directory.
"""
from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import numpy as np


def _writer_class():
    import h5py
    import meshio

    class _BesideWriter(meshio.xdmf.TimeSeriesWriter):
        def __enter__(self):
            self.h5_filename = str(self.filename.with_suffix(".h5"))
            self.h5_file = h5py.File(self.h5_filename, "w")
            return self
    return _BesideWriter


def stage_field_series(xdmf: Path, points, triangles, region, t_us, w_nm):
    """Write the series for ``xdmf`` into a temporary folder beside it; returns the
    (temporary, final) pairs, .h5 first, for the caller to rename (and the folder is
    removed once empty)."""
    xdmf = Path(xdmf)
    xdmf.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=xdmf.parent, prefix=f".{xdmf.name}.", suffix=".tmpdir"))
    try:
        pts = np.column_stack([points, np.zeros(len(points))])
        with _writer_class()(tmp / xdmf.name) as writer:
            writer.write_points_cells(pts, [("triangle", np.asarray(triangles))])
            for i, t in enumerate(t_us):
                writer.write_data(float(t), point_data={"w_nm": np.asarray(w_nm[i], float)},
                                  cell_data={"region": [np.asarray(region, float)]})
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    h5 = xdmf.with_suffix(".h5")
    return [(tmp / h5.name, h5), (tmp / xdmf.name, xdmf)]


def remove_staging_dirs(xdmf: Path) -> None:
    """Remove the (empty or stale) temporary folders of :func:`stage_field_series`."""
    xdmf = Path(xdmf)
    for d in xdmf.parent.glob(f".{xdmf.name}.*.tmpdir"):
        shutil.rmtree(d, ignore_errors=True)
