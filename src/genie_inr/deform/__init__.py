"""Deformation authoring: regularized Kelvinlet brushes, hinge bends, regions and trajectories."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.deform.bend import bend_displacement_envelope, bent_points
    from genie_inr.deform.brush_scale import MAX_BRUSH_EXTENT, MIN_BRUSH_LENGTH, check_brush_length, check_brush_scale
    from genie_inr.deform.defaults import BRUSHES, DEFAULT_POISSON_RATIO
    from genie_inr.deform.kelvinlets import (
        BISCALE_RATIO,
        grab_displacement,
        grab_displacement_envelope,
        scale_displacement,
        scale_displacement_envelope,
        twist_angles,
        twist_displacement_envelope,
    )
    from genie_inr.deform.region import (
        anchor_weights,
        ball_weights,
        load_vertex_selection,
        selection_weights,
        smoothstep,
    )
    from genie_inr.deform.rotation import rotated_points, unit_axis
    from genie_inr.deform.trajectory import (
        Deformation,
        deformation_sequence,
        deformation_steps,
        largest_displacement,
        trajectory_times,
    )
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = [
    "BISCALE_RATIO",
    "BRUSHES",
    "DEFAULT_POISSON_RATIO",
    "Deformation",
    "MAX_BRUSH_EXTENT",
    "MIN_BRUSH_LENGTH",
    "anchor_weights",
    "ball_weights",
    "bend_displacement_envelope",
    "bent_points",
    "check_brush_length",
    "check_brush_scale",
    "deformation_sequence",
    "deformation_steps",
    "largest_displacement",
    "grab_displacement",
    "grab_displacement_envelope",
    "load_vertex_selection",
    "rotated_points",
    "scale_displacement",
    "scale_displacement_envelope",
    "selection_weights",
    "smoothstep",
    "trajectory_times",
    "twist_angles",
    "twist_displacement_envelope",
    "unit_axis",
]
