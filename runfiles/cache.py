"""Where chiral-plates keeps what it can recompute: ``$CHIRAL_PLATES_CACHE`` (default
``~/.cache/chiral-plates``): operators, eigen studies and modal models per mesh
(:mod:`fem.operators`), generated device meshes and parsed mesh files (:mod:`meshes.io`).
Deleting it only costs time."""
from __future__ import annotations

import os
from pathlib import Path


def cache_dir() -> Path:
    """The cache folder (``$CHIRAL_PLATES_CACHE``)."""
    return Path(os.environ.get("CHIRAL_PLATES_CACHE", Path.home() / ".cache" / "chiral-plates"))
