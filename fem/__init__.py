"""Plate physics: material, forms, clamped Argyris operators, eigen study (rad/µs, µm, pg).

The names below load on first use (PEP 562): ``import fem.material`` for a command
line's choices costs the material module, not the eigen solver and the mesh stack.
"""
import importlib

_HOMES = {"Material": "material", "Prestress": "material",
          "boundary_layer_width_um": "material", "PlateOperators": "operators",
          "plate_operators": "operators", "EigenResult": "eigen", "eigen_study": "eigen"}

__all__ = list(_HOMES)


def __getattr__(name: str):
    if name in _HOMES:
        return getattr(importlib.import_module(f".{_HOMES[name]}", __name__), name)
    raise AttributeError(f"module 'fem' has no attribute '{name}'")
