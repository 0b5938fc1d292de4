"""The settings of ``genie-inr mesh``: a head's zero level set on a regular grid."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.shared_options import (
    FRAMES,
    DeviceOption,
    HeadOption,
    JsonOption,
    MemoryBudgetOption,
    ModelOption,
    OutputOption,
)

#: How ``mesh`` evaluates the grid.
MESH_METHODS = ("auto", "dense", "band")


@dataclass(frozen=True, kw_only=True)
class MeshConfig(ModelOption, OutputOption, HeadOption, MemoryBudgetOption, DeviceOption, JsonOption):
    """How to mesh one head of a model."""

    output: str
    """Mesh to write (.ply or .obj)."""
    resolution: int = 256
    """Grid nodes per axis, at least {mesh.MIN_RESOLUTION}."""
    head: int = HeadOption.head
    """Head to mesh."""
    frame: str = FRAMES[0]
    """Write vertices in the shape's original frame or in the normalized [-1, 1]^3 frame."""
    method: str = MESH_METHODS[0]
    """dense: evaluate the network on every grid node; band: cached features in a narrow band around the surface,
    refined coarse to fine (same mesh, far less work); auto: band for checkpoints with recorded edits, dense
    otherwise."""
    memory_budget: float = MemoryBudgetOption.memory_budget
    """Most GiB of cached band features for --method band."""
