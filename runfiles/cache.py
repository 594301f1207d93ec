"""Where chiral-plates keeps what it can recompute: ``$CHIRAL_PLATES_CACHE`` (default
``~/.cache/chiral-plates``): operators, eigen studies and modal models per mesh
(:mod:`fem.operators`), generated device meshes and parsed mesh files (:mod:`meshes.io`).
Deleting it only costs time, and so does a cache that cannot be written: an entry is
written atomically or not at all (:func:`store`)."""
from __future__ import annotations

import os
import zipfile
from pathlib import Path

import numpy as np

from .atomic import atomic_write

UNREADABLE = (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile)
"""What reading a missing, truncated or foreign cache entry raises: the caller rebuilds it."""


def cache_dir() -> Path:
    """The cache folder (``$CHIRAL_PLATES_CACHE``)."""
    return Path(os.environ.get("CHIRAL_PLATES_CACHE", Path.home() / ".cache" / "chiral-plates"))


def store(path, writer) -> None:
    """``writer(tmp_path)`` renamed onto the cache entry ``path`` (:func:`atomic_write`);
    nothing where the cache is read-only (only time is lost)."""
    try:
        atomic_write(path, writer)
    except OSError:
        pass


def store_npz(path, arrays: dict) -> None:
    """The named ``arrays`` as the ``.npz`` cache entry ``path`` (:func:`store`)."""
    def write(tmp):
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)
    store(path, write)
