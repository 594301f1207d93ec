"""Shared plotting helpers for the figure scripts."""
from __future__ import annotations

from pathlib import Path

from runfiles import atomic_write


def pyplot():
    """matplotlib.pyplot on the Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, path) -> Path:
    """Write ``fig`` to ``path`` as PNG (atomically) and close it."""
    path = Path(path)
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=120, format="png"))
    pyplot().close(fig)
    return path


NUMERIC = dict(ls="none", marker="o", ms=4, color="k", label="full trimer (numerics)")
ANALYTIC = dict(color="tab:orange", lw=2, label="averaging theory")
