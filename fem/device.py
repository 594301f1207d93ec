"""A device file: one TOML that describes a ring plate, its membrane, prestress, damping
and pump, taken by every command as ``--device FILE`` (flags override it) and recorded
whole in every run's configuration (``SimulationConfig.device``). docs/devices.md has the
format and the example devices (``examples/devices/``)::

    name = "ring5"
    [geometry]        # resonators N, side_um, hole_side_um; mesh = a grading preset
    resonators = 5    # (coarse, paper, fine) and/or its sizes h_bulk_um, h_edge_um,
    side_um = 11.0    # edge_slope, h_corner_um, corner_slope
    hole_side_um = 4.0
    mesh = "paper"
    [material]        # preset = "graphene" | "sin" | "mos2", and/or thickness_nm,
    preset = "graphene"   # youngs_modulus_pa, poisson_ratio, density_kg_per_m3
    [prestress]       # sigma0_pa, model ("equilibrated" or "prescribed")
    sigma0_pa = 1e7
    [damping]         # q_factor (Q at ω1) and/or stiffness_damping_us (β_dK)
    q_factor = 100
    [pump]            # delta_prime, gamma_rad_per_us (default 2ω1) or detuning (Γ/2ω1)
    delta_prime = 0.1
    [modal]           # modes: the modal model's default count for this device
    modes = 61        # (--modes overrides; without it fem.modal.DEFAULT_MODES)

A device whose geometry and grading are a committed preset's uses that preset's mesh
(the paper's trimer is ``paper``, bit for bit); any other mesh is generated once and kept
in the cache (``$CHIRAL_PLATES_CACHE/meshes``), named by its spec's hash.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path

from meshes import PRESETS, MeshSpec

from .material import Material, material_preset

SECTIONS = {
    "geometry": ("resonators", "side_um", "hole_side_um", "mesh", "h_bulk_um", "h_edge_um",
                 "edge_slope", "h_corner_um", "corner_slope"),
    "material": ("preset", "thickness_nm", "youngs_modulus_pa", "poisson_ratio",
                 "density_kg_per_m3"),
    "prestress": ("sigma0_pa", "model"),
    "damping": ("q_factor", "stiffness_damping_us"),
    "pump": ("delta_prime", "gamma_rad_per_us", "detuning"),
    "modal": ("modes",),
}
"""The sections of a device file and their keys: anything else is refused."""

PLATE_ONLY = ("material", "sigma0_pa", "prestress_model", "stiffness_damping_us", "device",
              "detuning")
"""The run fields that describe the plate itself (and the pump's detuning, which no
command but ``simulate`` has a flag for), beside its mesh, Q, δ′ and Γ: what the model
builders take as ``plate=`` (:func:`fem.modal.modal_model`)."""

GRADING = ("h_bulk_um", "h_edge_um", "edge_slope", "h_corner_um", "corner_slope")


def _number(where: str, value, integer: bool = False):
    kinds = (int,) if integer else (int, float)
    if isinstance(value, bool) or not isinstance(value, kinds):
        raise ValueError(f"{where} must be {'an integer' if integer else 'a number'}, "
                         f"got {value!r}")
    return value if integer else float(value)


@dataclass(frozen=True)
class Device:
    """A device: its mesh spec, material and the run fields it sets.

    Attributes
    ----------
    name
        The device's name (the file's stem unless it says).
    spec
        The mesh: geometry and grading.
    material
        The membrane.
    fields
        The :class:`fem.config.SimulationConfig` fields the file sets (``sigma0_pa``,
        ``prestress_model``, ``q_factor``, ``stiffness_damping_us``, ``delta_prime``,
        ``gamma_rad_per_us``).
    source
        The file's content, as read (what a run records).
    modes
        The modal model's mode count for this device (``[modal] modes``), or None: a ring's
        modes are shared by N resonators, so a larger ring needs more of them than the
        trimer's default for the same accuracy (docs/rings.md).
    """

    name: str
    spec: MeshSpec
    material: Material
    fields: dict = field(default_factory=dict)
    source: dict = field(default_factory=dict)
    modes: int | None = None

    @classmethod
    def from_dict(cls, raw: dict, name: str = "device") -> "Device":
        """From a device file's content; ValueError (one line) naming a bad key or value."""
        unknown = sorted(set(raw) - set(SECTIONS) - {"name", "description"})
        if unknown:
            raise ValueError(f"device {name}: unknown section or key '{unknown[0]}' (sections: "
                             f"{', '.join(SECTIONS)})")
        try:
            return cls._parse(raw, name)
        except ValueError as exc:
            raise ValueError(f"device {name}: {exc}") from None

    @classmethod
    def _parse(cls, raw: dict, name: str) -> "Device":
        sections = {}
        for section, keys in SECTIONS.items():
            body = raw.get(section, {})
            if not isinstance(body, dict):
                raise ValueError(f"[{section}] must be a table")
            bad = sorted(set(body) - set(keys))
            if bad:
                raise ValueError(f"unknown key '{bad[0]}' in [{section}] "
                                 f"(one of {', '.join(keys)})")
            sections[section] = body
        modes = sections["modal"].get("modes")
        if modes is not None and not 3 <= _number("[modal] modes", modes, True) <= 200:
            raise ValueError(f"[modal] modes must be 3 to 200, got {modes}")
        return cls(str(raw.get("name", name)), _spec(sections["geometry"], name),
                   _material(sections["material"], name), _fields(sections, name), dict(raw),
                   modes)

    @classmethod
    def read(cls, path) -> "Device":
        """The device file at ``path``."""
        from runfiles.config import read_toml

        return cls.from_dict(read_toml(path, "device file"), Path(path).stem)

    @property
    def resonators(self) -> int:
        """N."""
        return self.spec.geometry.n_regions

    def preset(self) -> str | None:
        """The committed preset whose spec this is, or None."""
        return next((k for k, v in PRESETS.items() if v == self.spec), None)

    def mesh(self) -> str:
        """What a run's ``mesh`` names: the preset, else the cached generated mesh file."""
        preset = self.preset()
        return preset if preset is not None else str(cached_mesh(self.spec))

    def config_fields(self) -> dict:
        """The run fields of this device: ``mesh``, ``material`` (its values) and
        :attr:`fields`, and the device itself (``device``)."""
        return {"mesh": self.mesh(), "material": self.material.to_dict(), **self.fields,
                "device": {"name": self.name, **self.source}}


def plate_part(fields: dict) -> tuple[dict, dict]:
    """(the rest, the plate's own fields :data:`PLATE_ONLY`) of run ``fields``."""
    plate = {k: v for k, v in fields.items() if k in PLATE_ONLY}
    return {k: v for k, v in fields.items() if k not in PLATE_ONLY}, plate


def _spec(geometry: dict, name: str) -> MeshSpec:
    base = geometry.get("mesh", "paper")
    if base not in PRESETS:
        raise ValueError(f"[geometry] mesh = {base!r} is not a grading preset "
                         f"({', '.join(PRESETS)}); give its sizes ({', '.join(GRADING)})")
    shape = {k: _number(f"[geometry] {k}", geometry[k], k == "resonators")
             for k in ("resonators", "side_um", "hole_side_um") if k in geometry}
    sizes = {k: _number(f"[geometry] {k}", geometry[k]) for k in GRADING if k in geometry}
    spec = PRESETS[base]
    return dataclasses.replace(spec, geometry=dataclasses.replace(spec.geometry, **shape),
                               **sizes)


def _material(body: dict, name: str) -> Material:
    base = material_preset(body["preset"]) if "preset" in body else Material()
    values = {k: _number(f"[material] {k}", v) for k, v in body.items() if k != "preset"}
    return dataclasses.replace(base, **values)


def _fields(sections: dict, name: str) -> dict:
    out = {}
    pre, damp, pump = sections["prestress"], sections["damping"], sections["pump"]
    if "sigma0_pa" in pre:
        out["sigma0_pa"] = _number("[prestress] sigma0_pa", pre["sigma0_pa"])
    if "model" in pre:
        out["prestress_model"] = str(pre["model"])
    for key, section in (("q_factor", damp), ("stiffness_damping_us", damp),
                         ("delta_prime", pump), ("gamma_rad_per_us", pump),
                         ("detuning", pump)):
        if key in section:
            out[key] = _number(f"[{'damping' if section is damp else 'pump'}] {key}",
                               section[key])
    if "gamma_rad_per_us" in out and "detuning" in out:
        raise ValueError("[pump] gives gamma_rad_per_us or detuning, not both")
    return out


def cached_mesh(spec: MeshSpec) -> Path:
    """The mesh file of ``spec`` in the cache, generated (gmsh) the first time."""
    from meshes import generate_mesh, save_mesh
    from runfiles import cache_dir

    digest = hashlib.sha256(json.dumps(spec.to_dict(), sort_keys=True).encode()).hexdigest()
    g = spec.geometry
    path = cache_dir() / "meshes" / f"ring{g.n_regions}-{digest[:16]}.vtu"
    if not (path.exists() and path.with_suffix(".json").exists()):
        path.parent.mkdir(parents=True, exist_ok=True)
        tm = generate_mesh(spec)
        tm.name = path.stem
        save_mesh(tm, path)
    return path


