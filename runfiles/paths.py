"""The one prefix rule, and checks that an output can be written before computing it.

``RunPaths.from_prefix("runs/dp0.1")`` and ``RunPaths.from_prefix("runs/dp0.1.npz")``
name the same run: a trailing ``.npz``, ``.csv`` or ``.json`` is the file type, anything
else (``.1`` here) is part of the name.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from .errors import OutputLocationError

RUN_SUFFIXES = (".npz", ".csv", ".json")


@dataclass(frozen=True)
class RunPaths:
    """Every file of one run, from its prefix (``stem``)."""

    stem: Path

    @classmethod
    def from_prefix(cls, prefix) -> "RunPaths":
        """The run named by ``prefix``, with or without one of the run files' suffixes."""
        text = os.fspath(prefix)
        if not text.strip():
            raise OutputLocationError("the run prefix is empty")
        if text.endswith(("/", os.sep)) or Path(text).is_dir():
            raise OutputLocationError(f"run prefix '{text}' is a directory: give a prefix like "
                                      f"{Path(text) / 'run'}")
        for suffix in (".ckpt.npz",) + RUN_SUFFIXES:
            if text.endswith(suffix) and len(text) > len(suffix):
                text = text[: -len(suffix)]
                break
        return cls(Path(text))

    def _with(self, tail: str) -> Path:
        return self.stem.parent / f"{self.stem.name}{tail}"

    @property
    def npz(self) -> Path:
        """Traces, end state and mesh key."""
        return self._with(".npz")

    @property
    def csv(self) -> Path:
        """``time_us,w0_nm,…``: the traces for any program."""
        return self._with(".csv")

    @property
    def json(self) -> Path:
        """Inputs, frequencies, read-outs, versions; written last (the set's commit)."""
        return self._with(".json")

    @property
    def checkpoint(self) -> Path:
        """The resumable state of a run in progress."""
        return self._with(".ckpt.npz")

    @property
    def fields(self) -> Path:
        """XDMF time series of w at the vertices (ParaView), beside :attr:`fields_h5`."""
        return self._with("_fields.xdmf")

    @property
    def fields_h5(self) -> Path:
        """The heavy data of :attr:`fields`."""
        return self._with("_fields.h5")

    @property
    def lock(self) -> Path:
        """Held by the one process writing this run."""
        return self._with(".lock")

    def outputs(self) -> list[Path]:
        """The files a finished run leaves (without field snapshots)."""
        return [self.npz, self.csv, self.json]

    def check_writable(self) -> "RunPaths":
        """Refuse, before any work, a run whose files cannot be written."""
        for p in self.outputs() + [self.checkpoint, self.fields, self.fields_h5, self.lock]:
            check_output_file(p, "run file")
        return self


def _first_existing(path: Path) -> Path:
    p = path
    while not p.exists():
        if p.parent == p:
            break
        p = p.parent
    return p


def check_output_file(path, what: str = "output") -> Path:
    """Refuse, before any work, a file output that cannot be written: a directory, a path
    under a file, or a folder without write permission. Returns the path."""
    path = Path(path)
    if not os.fspath(path).strip():
        raise OutputLocationError(f"the {what} path is empty")
    if path.is_dir():
        raise OutputLocationError(f"{what} '{path}' is a directory")
    if path.exists() and not os.access(path, os.W_OK):
        raise OutputLocationError(f"{what} '{path}' exists and is not writable")
    _check_folder(path.parent, what, path)
    return path


def check_output_dir(path, what: str = "output folder") -> Path:
    """Refuse a folder output that cannot be created or written into. Returns the path."""
    path = Path(path)
    if not os.fspath(path).strip():
        raise OutputLocationError(f"the {what} path is empty")
    if path.exists() and not path.is_dir():
        raise OutputLocationError(f"{what} '{path}' exists and is not a directory")
    _check_folder(path, what, path)
    return path


def _check_folder(folder: Path, what: str, target: Path) -> None:
    base = _first_existing(folder.resolve() if folder != Path("") else Path("."))
    if not base.is_dir():
        raise OutputLocationError(f"{what} '{target}' lies under '{base}', which is a file")
    if not os.access(base, os.W_OK | os.X_OK):
        raise OutputLocationError(f"{what} '{target}': no permission to write in '{base}'")
