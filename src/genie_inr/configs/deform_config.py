"""The settings of ``genie-inr deform``: a mesh deformed by a brush into a sequence of meshes."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.brush_options import BrushOptions
from genie_inr.configs.shared_options import OutFolderOption

#: The mesh formats ``deform`` writes.
MESH_FORMATS = ("ply", "obj")


@dataclass(frozen=True, kw_only=True)
class DeformConfig(BrushOptions, OutFolderOption):
    """The mesh, the brush, and the meshes to write."""

    mesh: str
    """Mesh file (.obj .ply .stl .off) or a shape name."""
    steps: int = 5
    """Meshes to write, input and full deformation included."""
    out: str
    """Folder for step-K meshes and deformation.json."""
    format: str = MESH_FORMATS[0]
    """Mesh file format."""
