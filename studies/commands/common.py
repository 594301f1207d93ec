"""What every command shares: the usage error, ``--json`` output, material flags."""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import typing


class UsageError(Exception):
    """Bad input from the command line: reported in one line, exit code 2."""


class Parser(argparse.ArgumentParser):
    """argparse with its own errors as one line and exit code 2."""

    def error(self, message):
        """One line on stderr, exit code 2."""
        self.exit(2, f"{self.prog}: error: {message}\n")


def add_json(p) -> None:
    """The ``--json`` flag: the last line printed is one JSON object."""
    p.add_argument("--json", action="store_true", help="print one JSON line last")


def emit(payload: dict, as_json: bool, human: str) -> None:
    """Print ``payload`` as one JSON line, or the human-readable text."""
    print(json.dumps(payload, allow_nan=False) if as_json else human)


def finite_or_none(x):
    """x as a float, or None where it is missing or not finite (JSON has no NaN)."""
    return None if x is None or not math.isfinite(x) else float(x)


def add_dataclass_flags(p, cls, fields, help_of=None) -> None:
    """One ``--field-name`` flag per name in ``fields`` of dataclass ``cls``, default None
    (the dataclass owns the default, which the help text quotes)."""
    defaults = {f.name: f.default for f in dataclasses.fields(cls)}
    types = typing.get_type_hints(cls)
    for name in fields:
        kind = next((k for k in (int, str, float) if k in (types[name],) + typing.get_args(
            types[name])), float)
        text = (help_of or {}).get(name, name.replace("_", " "))
        p.add_argument(f"--{name.replace('_', '-')}", type=kind, default=None,
                       help=f"{text} (default {defaults[name]})")


def given(args, names) -> dict:
    """The flags among ``names`` that were given on the command line."""
    return {k: getattr(args, k) for k in names if getattr(args, k, None) is not None}


MATERIAL_FIELDS = ("thickness_nm", "youngs_modulus_pa", "poisson_ratio", "density_kg_per_m3")


def add_material_flags(p) -> None:
    """Flags for :class:`fem.material.Material` and σ0 (defaults from the dataclasses)."""
    from fem.material import Material, Prestress

    add_dataclass_flags(p, Material, MATERIAL_FIELDS)
    add_dataclass_flags(p, Prestress, ("sigma0_pa",), {"sigma0_pa": "base prestress σ0 (Pa)"})
