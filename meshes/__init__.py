"""Geometry of ring plates (the trimer: N = 3), gmsh mesh generation, preset meshes and mesh I/O."""
from .geometry import GeometryError, RingGeometry, TrimerGeometry
from .generate import PRESETS, MeshSpec
from .io import TrimerMesh, generate_mesh, load_mesh, preset_path, save_mesh

__all__ = ["GeometryError", "RingGeometry", "TrimerGeometry", "MeshSpec", "PRESETS", "TrimerMesh",
           "generate_mesh", "load_mesh", "save_mesh", "preset_path"]
