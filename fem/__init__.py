"""Plate physics: material, forms, clamped Argyris operators, eigen study (rad/µs, µm, pg)."""
from .eigen import EigenResult, eigen_study
from .material import Material, Prestress, boundary_layer_width_um
from .operators import PlateOperators, plate_operators

__all__ = ["Material", "Prestress", "boundary_layer_width_um", "PlateOperators",
           "plate_operators", "EigenResult", "eigen_study"]
