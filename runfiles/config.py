"""Configurations as data: a frozen dataclass from a dict (TOML, JSON), types checked.

TOML and JSON carry types, and a wrong one is refused rather than coerced: ``nonlinear
= "no"`` is not a bool, ``steps_per_period = 50.5`` not an int; an int is accepted where
a float is expected. Unknown keys are refused by name.
"""
from __future__ import annotations

import dataclasses
import math
import tomllib
import types
import typing
from pathlib import Path

from .errors import RunFileError


def _accepts(kind, value) -> bool:
    if kind is typing.Any:
        return True
    origin = typing.get_origin(kind)
    if origin in (typing.Union, types.UnionType):
        return any(_accepts(k, value) for k in typing.get_args(kind))
    if kind is type(None):
        return value is None
    if kind is bool:
        return isinstance(value, bool)
    if kind is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if kind is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if origin is not None:
        kind = origin
    return isinstance(value, kind)


def _wants_float(kind) -> bool:
    """A float field (possibly optional) that takes no int of its own."""
    kinds = typing.get_args(kind) if typing.get_origin(kind) in (typing.Union, types.UnionType) \
        else (kind,)
    return float in kinds and int not in kinds


def _type_name(kind) -> str:
    if typing.get_origin(kind) in (typing.Union, types.UnionType):
        return " or ".join(_type_name(k) for k in typing.get_args(kind))
    return "none" if kind is type(None) else getattr(kind, "__name__", str(kind))


def config_from_dict(cls, values: dict, where: str = "configuration"):
    """``cls(**values)`` after checking every key exists and every value has its type
    (ints given for float fields become floats)."""
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - names)
    if unknown:
        raise ValueError(f"unknown configuration keys in {where}: {', '.join(unknown)}")
    clean = {}
    for k, v in values.items():
        if not _accepts(hints[k], v):
            raise ValueError(f"{where}: {k} must be {_type_name(hints[k])}, "
                             f"got {type(v).__name__} {v!r}")
        if isinstance(v, float) and not math.isfinite(v):
            raise ValueError(f"{where}: {k} must be finite, got {v}")
        # an int given for a float field is stored as the float it means (one hash per value)
        clean[k] = float(v) if _wants_float(hints[k]) and isinstance(v, int) else v
    return cls(**clean)


def read_toml(path, what: str = "file") -> dict:
    """The TOML file at ``path`` as a dict; a missing or unreadable file is a one-line
    :class:`RunFileError` ("no WHAT 'PATH'", or the parser's first line)."""
    try:
        return tomllib.loads(Path(path).read_text())
    except FileNotFoundError:
        raise RunFileError(f"no {what} '{path}'") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError, IsADirectoryError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else "unreadable"
        raise RunFileError(f"{path}: {first}") from None
