"""Checkpoints of a run in progress: its state and partial traces, keyed by its config.

A checkpoint belongs to one configuration (``config_key``, a hash of every input that
determines the trace); resuming under another configuration is refused.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .atomic import atomic_write
from .errors import RunFileError
from .run import load_npz


def save_checkpoint(path, config_key: str, arrays: dict) -> None:
    """Write ``arrays`` (plain numpy values) and the key atomically to ``path``."""
    payload = dict(arrays, config_key=config_key, kind="chiral-plates checkpoint")

    def write(tmp):
        with open(tmp, "wb") as fh:
            np.savez(fh, **payload)
    atomic_write(path, write)


def load_checkpoint(path, config_key: str, required=()) -> dict:
    """The arrays of the checkpoint at ``path``, if it belongs to ``config_key``."""
    path = Path(path)
    data = load_npz(path, "checkpoint")
    if str(data.get("kind", "")) != "chiral-plates checkpoint" or "config_key" not in data:
        raise RunFileError(f"{path} is not a chiral-plates checkpoint")
    if str(data["config_key"]) != config_key:
        raise RunFileError(f"checkpoint {path} belongs to another configuration")
    missing = set(required) - set(data)
    if missing:
        raise RunFileError(f"checkpoint {path} lacks {', '.join(sorted(missing))}")
    return data
