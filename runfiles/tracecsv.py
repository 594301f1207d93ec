"""Centroid traces as CSV: ``time_us,w0_nm,w1_nm,w2_nm`` (one column per region)."""
from __future__ import annotations

import numpy as np


def trace_header(n_regions: int) -> str:
    """``time_us,w0_nm,…,w{N−1}_nm``."""
    return "time_us," + ",".join(f"w{j}_nm" for j in range(n_regions))


def write_trace_csv(path, time_us, w_nm) -> None:
    """Write the traces with the header of :func:`trace_header` (not atomic by itself)."""
    w = np.asarray(w_nm)
    data = np.column_stack([np.asarray(time_us), w.T])
    np.savetxt(path, data, delimiter=",", comments="", header=trace_header(w.shape[0]),
               fmt="%.10g")
