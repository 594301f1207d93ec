"""Results keyed by their inputs: one stage of a workflow, one case of a sweep.

A result lives in ``ROOT/<name>-<key>/`` where ``key`` hashes the inputs (canonical
JSON) and the code version, so a changed input, or a new version of the package, is a
new folder and an old result is never read for new inputs. The folder's ``RESULT.json``
is written last and atomically: it is the commit of the result; a folder without it is
unfinished and is recomputed. Used by ``chiral-plates reproduce`` (its stages) and
``chiral-plates sweep`` (its cases).
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

from .atomic import atomic_write

RESULT_FILE = "RESULT.json"


def code_version() -> str:
    """The installed package's version (part of every key)."""
    try:
        return metadata.version("chiral-plates")
    except metadata.PackageNotFoundError:   # run from a source tree that is not installed
        return "source"


def input_key(inputs: dict, length: int = 16) -> str:
    """A stable hash of ``inputs`` (JSON: sorted keys, no whitespace) and the code version."""
    text = json.dumps({"inputs": inputs, "version": code_version()}, sort_keys=True,
                      separators=(",", ":"), allow_nan=False, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:length]


@dataclass(frozen=True)
class KeyedResult:
    """The folder of one keyed result under ``root``."""

    root: Path
    name: str
    inputs: dict

    @property
    def key(self) -> str:
        """The hash of the inputs and the code version."""
        return input_key({"name": self.name, **self.inputs})

    @property
    def folder(self) -> Path:
        """``root/<name>-<key>``: where the result's files go."""
        return Path(self.root) / f"{self.name}-{self.key}"

    @property
    def done(self) -> bool:
        """True when the result was committed (its RESULT.json exists and reads)."""
        return self.load() is not None

    def load(self) -> dict | None:
        """The committed result, or None when there is none (or it is unreadable)."""
        try:
            return json.loads((self.folder / RESULT_FILE).read_text())["result"]
        except (OSError, ValueError, KeyError, TypeError):
            return None

    def commit(self, result: dict) -> dict:
        """Write RESULT.json (inputs, key, result) atomically: the result is final."""
        self.folder.mkdir(parents=True, exist_ok=True)
        text = json.dumps({"name": self.name, "key": self.key, "inputs": self.inputs,
                           "version": code_version(), "result": result}, indent=1,
                          allow_nan=False, default=str)
        atomic_write(self.folder / RESULT_FILE, lambda tmp: Path(tmp).write_text(text))
        return result
