"""A model's own zero level set as a :class:`Shape`, for sampling bands around it."""

from __future__ import annotations

from genie_inr.mesh.extraction import extract_mesh
from genie_inr.model import EditableModel
from genie_inr.shapes import Shape

SURFACE_RESOLUTION = 128


def model_surface_shape(model: EditableModel, head: int = 0, resolution: int = SURFACE_RESOLUTION) -> Shape:
    """Return head ``head``'s zero level set (marching cubes at ``resolution``) as a mesh shape.

    Its ``signed_distance`` is the distance to that mesh, so surface and band distributions can be
    drawn around a model whose training shape is not at hand.
    """
    V, F = extract_mesh(model, resolution, head)
    return Shape(f"zero level set of head {head}", V, F)
