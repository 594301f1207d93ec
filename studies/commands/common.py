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


def number(kind=float, *, lo=None, hi=None, lo_open=False, hi_open=False):
    """An argparse type: a finite ``kind`` (float or int) in [lo, hi] (open ends where asked).

    ``int`` refuses "50.5"; every kind refuses NaN, ±inf and values out of range, with a
    one-line message naming the bound.
    """
    def parse(text: str):
        try:
            value = int(text) if kind is int else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected {'an integer' if kind is int else 'a number'}, got {text!r}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be finite, got {text}")
        if lo is not None and (value < lo or (lo_open and value == lo)):
            raise argparse.ArgumentTypeError(f"must be {'>' if lo_open else '≥'} {lo}, got {text}")
        if hi is not None and (value > hi or (hi_open and value == hi)):
            raise argparse.ArgumentTypeError(f"must be {'<' if hi_open else '≤'} {hi}, got {text}")
        return value
    parse.__name__ = kind.__name__
    return parse


POSITIVE = number(lo=0, lo_open=True)
NON_NEGATIVE = number(lo=0)


def add_json(p) -> None:
    """The ``--json`` flag: the last line printed is one JSON object."""
    p.add_argument("--json", action="store_true", help="print one JSON line last")


def emit(payload: dict, as_json: bool, human: str) -> None:
    """Print ``payload`` as one JSON line (naming the sparse solver in use, as every JSON
    output does), or the human-readable text."""
    if as_json:
        from dynamics.linsolve import backend_name

        payload = {**payload, "sparse_solver": payload.get("sparse_solver", backend_name())}
    print(json.dumps(payload, allow_nan=False) if as_json else human)


class LateProgress:
    """Progress lines on stderr for long work only: silent for its first ``after_s``
    seconds (a short command prints its answer and nothing else), then at most one line
    every ``every_s`` seconds; never with ``quiet`` (``--json``). Call it with the line."""

    def __init__(self, quiet: bool, after_s: float = 5.0, every_s: float = 10.0):
        import time

        self.quiet, self.every_s, self._clock = quiet, every_s, time.perf_counter
        self.started = self._clock()
        self._next = self.started + after_s

    def __call__(self, line: str) -> None:
        import sys

        now = self._clock()
        if self.quiet or now < self._next:
            return
        self._next = now + self.every_s
        print(f"  [{now - self.started:.0f} s] {line}", file=sys.stderr, flush=True)


def finite_or_none(x):
    """x as a float, or None where it is missing or not finite (JSON has no NaN)."""
    return None if x is None or not math.isfinite(x) else float(x)


def add_dataclass_flags(p, cls, fields, help_of=None, types_of=None, required=()) -> None:
    """One ``--field-name`` flag per name in ``fields`` of dataclass ``cls``, default None
    (the dataclass owns the default, which the help text quotes; a name in ``required``
    has none the command uses, and its help says so). ``types_of`` gives a field its
    argparse type (a :func:`number` validator); others get finite numbers of the field's
    type, or strings."""
    defaults = {f.name: f.default for f in dataclasses.fields(cls)}
    types = typing.get_type_hints(cls)
    for name in fields:
        kind = next((k for k in (int, str, float) if k in (types[name],) + typing.get_args(
            types[name])), float)
        parse = (types_of or {}).get(name, str if kind is str else number(kind))
        text = (help_of or {}).get(name, name.replace("_", " "))
        note = "required, here or in --config" if name in required else \
            f"default {defaults[name]}"
        p.add_argument(f"--{name.replace('_', '-')}", type=parse, default=None,
                       help=f"{text} ({note})")


def given(args, names) -> dict:
    """The flags among ``names`` that were given on the command line."""
    return {k: getattr(args, k) for k in names if getattr(args, k, None) is not None}


MATERIAL_FIELDS = ("thickness_nm", "youngs_modulus_pa", "poisson_ratio", "density_kg_per_m3")


def add_material_flags(p) -> None:
    """Flags for :class:`fem.material.Material` and σ0 (defaults from the dataclasses)."""
    from fem.material import Material, Prestress

    add_dataclass_flags(p, Material, MATERIAL_FIELDS,
                        types_of={"thickness_nm": POSITIVE, "youngs_modulus_pa": POSITIVE,
                                  "density_kg_per_m3": POSITIVE,
                                  "poisson_ratio": number(lo=-1, hi=0.5, lo_open=True,
                                                          hi_open=True)})
    add_dataclass_flags(p, Prestress, ("sigma0_pa",), {"sigma0_pa": "base prestress σ0 (Pa)"},
                        {"sigma0_pa": POSITIVE})


def check_outputs(*files, folders=()) -> None:
    """Refuse, before any work, outputs that cannot be written (None entries skipped)."""
    from runfiles import check_output_dir, check_output_file

    for f in files:
        if f is not None:
            check_output_file(f)
    for d in folders:
        if d is not None:
            check_output_dir(d)


def given_flags(parser: argparse.ArgumentParser, argv) -> set:
    """The destinations of the options ``argv`` gives explicitly (abbreviations and
    ``--flag=value`` included): ``argv`` parsed again with every default replaced by a
    marker, so a flag typed with its default value still counts as given."""
    unset = object()
    parsers, saved, appended = [parser], [], set()
    while parsers:
        p = parsers.pop()
        for action in p._actions:           # argparse keeps no public list of them
            saved.append((action, action.default))
            # a repeatable flag appends to its default: None there, given where a list
            action.default = None if isinstance(action, argparse._AppendAction) else unset
            if action.default is None:
                appended.add(action.dest)
            if isinstance(action.choices, dict):             # the subcommands' parsers
                parsers += [c for c in action.choices.values()
                            if isinstance(c, argparse.ArgumentParser)]
    try:
        values = vars(parser.parse_args(argv))
    finally:
        for action, default in reversed(saved):
            action.default = default
    return {k for k, v in values.items()
            if v is not unset and not (k in appended and v is None)}


# --- the device file ---------------------------------------------------------------------
ARG_OF_FIELD = {"prestress_model": "prestress"}
"""A run field → its flag's attribute, where they differ."""
DEFAULTS = {"mesh": "paper"}
"""Defaults of flags a device may set: applied after it (a flag left unset is None)."""


def add_device(p, defaults=DEFAULTS) -> None:
    """The ``--device FILE`` flag (fem.device; flags given beside it override it);
    ``defaults``: the flags' defaults applied after the device (:data:`DEFAULTS`)."""
    p.add_argument("--device", help="device file (TOML: [geometry] [material] [prestress] "
                                    "[damping] [pump] [modal], docs/devices.md); flags "
                                    "override it")
    p.set_defaults(device_defaults=dict(defaults))


def add_modal_plate(p):
    """The modal plate's group of a command that also takes the discrete model:
    ``--mesh``, ``--device``, ``--modes``; returns the group for the command's own
    flags."""
    plate = p.add_argument_group("modal plate (--model modal)")
    plate.add_argument("--mesh", default=None, help="coarse, paper (default), fine, or a "
                                                    "mesh file")
    add_device(plate)
    add_modes(plate)
    return plate


def add_modes(p) -> None:
    """``--modes``: the modal model's mode count (a device's ``[modal] modes`` fills it)."""
    p.add_argument("--modes", type=number(int, lo=3, hi=200), default=None,
                   help="modes of the modal model (default: the device's [modal] modes, "
                        "else 34)")


def apply_device(args) -> None:
    """Fill the flags left unset from ``--device``, and set ``args.plate``: the plate fields
    (material, σ0, prestress model, β_dK, the device record) for the model builders. The
    material flags given override the device's material field by field."""
    plate, fields, applied = {}, {}, set()
    if getattr(args, "device", None):
        from fem.device import PLATE_ONLY, Device

        device = Device.read(args.device)
        for name, value in device.config_fields().items():
            arg = ARG_OF_FIELD.get(name, name)
            if hasattr(args, arg) and getattr(args, arg) is None:
                setattr(args, arg, value)
                applied.add(arg)
            if name in PLATE_ONLY:
                plate[name] = value
            else:
                fields[name] = value
        if device.modes is not None and getattr(args, "modes", 0) is None:
            args.modes = device.modes
            applied.add("modes")
        plate["material"] = {**plate["material"], **given(args, MATERIAL_FIELDS)}
        for name in ("sigma0_pa", "stiffness_damping_us"):
            if getattr(args, name, None) is not None:
                plate[name] = getattr(args, name)
        if getattr(args, "prestress", None) is not None:
            plate["prestress_model"] = args.prestress
    for name, value in getattr(args, "device_defaults", {}).items():
        if hasattr(args, name) and getattr(args, name) is None:
            setattr(args, name, value)
    # the device's own run fields, and the flags it filled (``simulate`` puts --config
    # between the two)
    args.plate, args.device_fields, args.device_set = plate, fields, applied
