"""What a case of each sweep kind may hold, checked before any cluster starts
(``chiral-plates sweep`` refuses the whole spec in one line) and again by each runner
(studies/sweepcases.py): one home per rule.

Names outside a kind's fields are refused; numbers must be numbers (TOML strings are
not), inside their ranges; the discrete model's parameters, a run's configuration and a
device file are checked by their own validators (:class:`reduced.model.TrimerParams`,
:class:`fem.config.SimulationConfig`, :class:`fem.device.Device`); a case's ``model``
must be one its kind runs.
"""
from __future__ import annotations

import math

TRIMER_FIELDS = ("epsilon", "delta", "k", "gamma", "alpha", "n")
"""The discrete model's parameters (:class:`reduced.model.TrimerParams`): case fields here, flags
of ``steady``, ``continuation`` and ``tongue`` (studies/commands/trimer.py adds them)."""

FIELDS = {
    "trimer": TRIMER_FIELDS + ("t_end", "dt", "window", "initial", "initial_norm", "seed"),
    "trimer-basin": TRIMER_FIELDS + ("points", "t_end", "seed"),
    "steady": TRIMER_FIELDS + ("model", "mesh", "delta_prime", "modes", "q_factor",
                               "gamma_rad_per_us", "branch", "device"),
    "threshold": ("mesh", "modes", "q_factor", "detuning", "delta_prime_max", "device"),
}
"""The fields of each kind (``simulate`` takes any run configuration field besides)."""

POSITIVE = ("t_end", "dt", "window", "initial_norm", "q_factor", "detuning",
            "delta_prime_max", "gamma_rad_per_us")
"""Fields that must be > 0 wherever a kind has them."""

MODELS = {"simulate": ("fem", "modal"), "steady": ("modal", "trimer")}
"""The models each kind runs (default first)."""


def _number(name: str, value, integer: bool = False) -> None:
    kinds = (int,) if integer else (int, float)
    if isinstance(value, bool) or not isinstance(value, kinds):
        raise ValueError(f"{name} must be {'a whole number' if integer else 'a number'}, "
                         f"got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")


def check_case(kind: str, case: dict) -> None:
    """ValueError, in one line naming the field, for a case ``kind`` cannot run."""
    if kind in FIELDS:
        extra = set(case) - set(FIELDS[kind])
        if extra:
            raise ValueError(f"unknown field(s) {', '.join(sorted(extra))}")
    if kind in MODELS and case.get("model", MODELS[kind][0]) not in MODELS[kind]:
        raise ValueError(f"model must be one of {', '.join(MODELS[kind])} for a {kind} case, "
                         f"got {case['model']!r}")
    for name in POSITIVE:
        if name in case:
            _number(name, case[name])
            if case[name] <= 0:
                raise ValueError(f"{name} must be positive, got {case[name]!r}")
    for name in ("points", "modes", "seed", "n"):
        if name in case:
            _number(name, case[name], integer=True)
    if "points" in case and case["points"] < 1:
        raise ValueError(f"points must be ≥ 1, got {case['points']}")
    if "modes" in case and not 3 <= case["modes"] <= 200:
        raise ValueError(f"modes must lie in [3, 200], got {case['modes']}")
    if kind == "threshold" and "q_factor" not in case and "device" not in case:
        raise ValueError("a threshold case needs q_factor (or a device that gives it)")
    if kind == "steady" and case.get("model") == "trimer":
        plate = sorted(set(case) - set(TRIMER_FIELDS) - {"model", "branch"})
        if plate:
            raise ValueError(f"{', '.join(plate)}: fields of the modal model, unused by "
                             "model = \"trimer\"")
    if kind.startswith("trimer") or (kind == "steady" and case.get("model") == "trimer"):
        for name in TRIMER_FIELDS:
            if name in case:
                _number(name, case[name], integer=name == "n")
        from reduced.model import TrimerParams

        TrimerParams(**{k: case[k] for k in TRIMER_FIELDS if k in case})
        return
    if kind == "steady":
        if "delta_prime" not in case and "device" not in case:
            raise ValueError("a modal steady case needs delta_prime")
        if set(case) & set(TRIMER_FIELDS):
            raise ValueError(f"{', '.join(sorted(set(case) & set(TRIMER_FIELDS)))}: fields "
                             "of model = \"trimer\", unused by the modal model")
    if kind in ("simulate", "steady", "threshold"):
        _check_plate(kind, case)


def with_device(case: dict) -> tuple[dict, dict]:
    """(case, plate): the case's fields over its ``device`` file's (its ``[modal] modes``
    as ``modes``; a case's Γ or detuning
    over the device's pump in either form), and the plate's own description apart
    (:func:`fem.device.plate_part`: material, σ0, prestress model, β_dK, the pump's
    detuning, the device record), for the model builders' ``plate=``."""
    from fem.config import over_pump
    from fem.device import Device, plate_part

    own = {k: v for k, v in case.items() if k != "device"}
    device = {}
    if "device" in case:
        d = Device.read(case["device"])
        device = {**d.config_fields(), **({"modes": d.modes} if d.modes is not None else {})}
    rest, plate = plate_part(over_pump(device, own))     # the case's pump over the device's
    own_rest, own_plate = plate_part(own)
    return {**rest, **own_rest}, {**plate, **own_plate}


def _check_plate(kind: str, case: dict) -> None:
    """The device file and the run configuration the case describes, by
    :class:`fem.config.SimulationConfig`'s own rules (δ′, Q, Γ, the material …): the whole
    of it for ``simulate``, the modal model's fields for ``steady`` and ``threshold``."""
    from fem.config import SimulationConfig

    fields, plate = with_device(case)
    if kind == "simulate":
        values = {k: v for k, v in fields.items() if k not in ("model", "modes")}
    else:
        values = {k: fields[k] for k in ("mesh", "delta_prime", "q_factor", "gamma_rad_per_us")
                  if k in fields}
    SimulationConfig.from_dict({**values, **plate})
