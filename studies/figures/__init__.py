"""One module per discrete-model figure of the paper; each has ``compute`` and ``plot``."""
from importlib import import_module

FIGURES = {
    "baselinespectra": "baselinespectra",
    "threepanel": "threepanel",
    "conservedqty": "conservedqty",
    "integralandextracted": "integralandextracted",
    "4panel": "fourpanel",
    "reducedplot": "reducedplot",
    "basin_radius": "basin_radius",
    "chirality": "chirality",
    "responselimit": "responselimit",
    "piover3": "piover3",
}


def figure_module(name: str):
    """The module of figure ``name`` (``compute`` and ``plot``)."""
    if name not in FIGURES:
        raise ValueError(f"unknown figure '{name}' (one of {', '.join(FIGURES)})")
    return import_module(f"{__name__}.{FIGURES[name]}")


def make_figure(name: str, path, quick: bool = False):
    """Compute and plot one figure; returns (path, data)."""
    mod = figure_module(name)
    data = mod.compute(quick=quick)
    return mod.plot(data, path), data
