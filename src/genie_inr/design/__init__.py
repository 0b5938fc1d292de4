"""The design space: a head moved along its Gram modes, its differentiable geometry, optimization and exploration."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.design.level_set_integrals import LevelSetIntegrals, smoothed_delta, smoothed_heaviside
    from genie_inr.design.optimization import CoefficientConstraint, OptimizationResult, optimize
    from genie_inr.design.point_distances import PointDistances
    from genie_inr.design.space import DesignSpace, SpaceBasis, compute_space_basis
    from genie_inr.design.space_file import load_design_space, save_design_space
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = [
    "CoefficientConstraint",
    "DesignSpace",
    "LevelSetIntegrals",
    "OptimizationResult",
    "PointDistances",
    "SpaceBasis",
    "compute_space_basis",
    "load_design_space",
    "optimize",
    "save_design_space",
    "smoothed_delta",
    "smoothed_heaviside",
]
