"""A model's own zero level set: as a :class:`Shape` for sampling, and the check that there is one."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from genie_inr.errors import GenieInputError
from genie_inr.mesh.extraction import GRID_HIGH, GRID_LOW, extract_mesh, grid_points
from genie_inr.model import EditableModel, evaluate_sdf
from genie_inr.shapes import Shape

SURFACE_RESOLUTION = 128

#: Grid nodes per axis of the first look for a surface (:func:`require_model_surface`).
SURFACE_CHECK_RESOLUTION = 32
#: Sub-nodes per axis in each cell of the second look, around nodes closer to zero than a cell diagonal.
SURFACE_CHECK_REFINEMENT = 4
#: Least longest side of the inside's bounding box that counts as a surface. Every shape is normalized to a
#: longest side of 1.8, so anything this small is a speck left by a failed fit, not the shape.
MIN_SURFACE_EXTENT = 0.1


class NoSurfaceError(GenieInputError):
    """A model whose zero level set is empty in [-1, 1]^3, or only a speck: there is nothing to mesh or edit."""


def model_surface_shape(model: EditableModel, head: int = 0, resolution: int = SURFACE_RESOLUTION) -> Shape:
    """Return head ``head``'s zero level set (marching cubes at ``resolution``) as a mesh shape.

    Its ``signed_distance`` is the distance to that mesh, so surface and band distributions can be
    drawn around a model whose training shape is not at hand.
    """
    V, F = extract_mesh(model, resolution, head)
    return Shape(f"zero level set of head {head}", V, F)


def inside_extent(model: EditableModel, head: int = 0) -> tuple[float, bool]:
    """Return (longest side of the bounding box of the points found inside, whether any point is outside).

    The points are the nodes of a ``SURFACE_CHECK_RESOLUTION``^3 grid over [-1, 1]^3 and, when those
    leave the answer within two cells of ``MIN_SURFACE_EXTENT`` (an inside of a few nodes, or none), a
    ``SURFACE_CHECK_REFINEMENT`` times finer grid in the cells around every node whose value is below a
    cell diagonal: for a field that grows at most as fast as distance (an SDF), a thin inside that the
    coarse nodes miss lies in such a cell. The side is 0 when no point is inside.
    """
    X = grid_points(SURFACE_CHECK_RESOLUTION)
    f = _head_values(model, X, head)
    step = (GRID_HIGH - GRID_LOW) / (SURFACE_CHECK_RESOLUTION - 1)
    if _longest_side(X[f < 0]) < MIN_SURFACE_EXTENT + 2 * step:
        near = X[f < step * np.sqrt(3.0)]
        offsets = np.linspace(-step, step, 2 * SURFACE_CHECK_REFINEMENT + 1)
        local = np.stack(np.meshgrid(offsets, offsets, offsets, indexing="ij"), axis=-1).reshape(-1, 3)
        points, values = [X], [f]
        for start in range(0, len(near), 256):
            Y = np.clip((near[start : start + 256, None, :] + local[None]).reshape(-1, 3), GRID_LOW, GRID_HIGH)
            points.append(Y)
            values.append(_head_values(model, Y, head))
        X, f = np.concatenate(points), np.concatenate(values)
    return _longest_side(X[f < 0]), bool(np.any(f > 0))


def _longest_side(P: NDArray[np.float64]) -> float:
    return float(np.max(P.max(axis=0) - P.min(axis=0))) if len(P) else 0.0


def require_model_surface(model: EditableModel, head: int = 0, what: str = "the model") -> None:
    """Raise :class:`NoSurfaceError` unless head ``head`` has a surface in [-1, 1]^3 (see :func:`inside_extent`).

    A surface needs points inside (negative) and outside (positive), and an inside whose bounding box
    is at least ``MIN_SURFACE_EXTENT`` across.

    Examples
    --------
    >>> import torch
    >>> from genie_inr.model import SirenConfig, build_model
    >>> model = build_model(SirenConfig(hidden_layers=2, hidden_dim=8, skip_in=()))
    >>> with torch.no_grad():
    ...     _ = model.final.bias.fill_(5.0)
    >>> require_model_surface(model)
    Traceback (most recent call last):
    ...
    genie_inr.mesh.model_surface.NoSurfaceError: the model has no surface: head 0 is positive everywhere ...
    """
    side, outside = inside_extent(model, head)
    if side == 0.0:
        raise NoSurfaceError(
            f"{what} has no surface: head {head} is positive everywhere in [-1, 1]^3 (no inside), so there is "
            "nothing to mesh or edit; a fit that ends like this usually had an inward-facing or open mesh"
        )
    if not outside:
        raise NoSurfaceError(f"{what} has no surface: head {head} is negative everywhere in [-1, 1]^3 (no outside)")
    if side < MIN_SURFACE_EXTENT:
        raise NoSurfaceError(
            f"{what} has no surface: head {head}'s inside is a speck {side:.3g} across (a shape spans 1.8), "
            "so there is nothing to mesh or edit"
        )


def _head_values(model: EditableModel, X: NDArray[np.float64], head: int) -> NDArray[np.float64]:
    values = evaluate_sdf(model, X)[:, head]
    bad = int(np.sum(~np.isfinite(values)))
    if bad:
        raise GenieInputError(f"the model is NaN or infinite at {bad} of {len(values)} points of [-1, 1]^3")
    return values
