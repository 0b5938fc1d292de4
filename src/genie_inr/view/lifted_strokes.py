"""The editor's drags and target edits of a lifted model: local solves on the lifted features.

A lifted editor's parameters are the lifted head's, K (D + 1) weights plus the lifted layer's bias last
(``head_parameters(model, head)``). Its mode sliders are the plain model's modes, each tiled over the K
functions (:func:`tiled_directions`), which is the same field change since the functions sum to 1. Drags
run :class:`~genie_inr.lift.LiftedDragEditor` with its local solve, which frees only the functions near the
handle and so holds the far field exactly; a stroke's keep toggle therefore adds no weights (a weighted
lifted drag would refactor for every new handle) and only says where far-surface motion is measured.
Brushes edit the plain last layer and are refused.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.edit import Drag, EditResult, shape_target
from genie_inr.errors import GenieInputError
from genie_inr.lift import (
    DEFAULT_LIFTED_RIDGE,
    LIFTED_EDIT_BIAS,
    LiftedDragEditor,
    LiftedDragResult,
    LiftedEditSession,
    LiftedModel,
    lift_record,
)
from genie_inr.shapes import Shape
from genie_inr.view.strokes import StrokeMove, StrokeSettings


def tiled_directions(directions: ArrayLike, num_functions: int) -> NDArray[np.float64]:
    """Return plain directions (D + 1, k), bias last, as lifted ones (K (D + 1) + 1, k): the same field changes.

    Examples
    --------
    >>> tiled_directions(np.array([[1.0], [2.0]]), 3).ravel().tolist()
    [1.0, 2.0, 1.0, 2.0, 1.0, 2.0, 0.0]
    """
    V = np.asarray(directions, dtype=np.float64)
    return np.vstack([np.tile(V, (num_functions, 1)), np.zeros((1, V.shape[1]))])


class LiftedStrokes:
    """Drags and target edits of a lifted model on fixed samples X (N, 3); the lifted Gram is formed on first use.

    Parameters
    ----------
    model : the lifted model.
    X : (N, 3) sample points (normalized frame).
    surface_resolution : marching-cubes resolution of the quadrature surface (volume, far-surface motion).
    """

    def __init__(self, model: LiftedModel, X: ArrayLike, surface_resolution: int) -> None:
        self.model = model
        self.X = np.asarray(X, dtype=np.float64)
        self.surface_resolution = surface_resolution
        self._session: LiftedEditSession | None = None
        self._editors: dict[int, LiftedDragEditor] = {}

    @property
    def session(self) -> LiftedEditSession:
        """The lifted features and Gram of the samples, made on first use (seconds, at N = 20,000 and m = 4)."""
        if self._session is None:
            self._session = LiftedEditSession(self.model, self.X)
        return self._session

    def editor(self, head: int) -> LiftedDragEditor:
        """Return the head's drag editor (one per head: its local factorizations are reused)."""
        if head not in self._editors:
            self._editors[head] = LiftedDragEditor(self.session, head, self.surface_resolution)
        return self._editors[head]

    def begin(self, head: int, theta: NDArray[np.float64], settings: StrokeSettings) -> LiftedDragEditor:
        """Rebase the head's editor on ``theta`` (lifted, bias last) and compute what depends on it once."""
        if settings.tool != "drag":
            raise GenieInputError(
                f"the {settings.tool} brush edits the plain last layer: a lifted model takes drags (tool 'drag')"
            )
        editor = self.editor(head)
        editor.rebase(theta[:-1])
        editor.gradients  # noqa: B018 (computed now, not on the first move)
        editor.surface  # noqa: B018
        return editor

    def solve(self, head: int, point: NDArray[np.float64], settings: StrokeSettings, move: StrokeMove):
        """Return the lifted drag of one handle position and its update with the bias entry (zero) appended."""
        drag = Drag(tuple(map(float, point)), tuple(map(float, move.target)))  # type: ignore[arg-type]
        result: LiftedDragResult = self.editor(head).drag(
            [drag],
            settings.radius,
            keep_weight=None,
            keep_volume=settings.keep_volume,
            far_distance=settings.keep_beyond,
        )
        return result, np.r_[result.delta, 0.0]

    def describe(self) -> str:
        """Return the line the editor prints at start-up: the partition, and what a lifted editor does."""
        p = self.model.partition
        return (
            f"lifted onto {p.functions_per_axis}^3 degree-{p.degree} B-splines: sliders move the plain modes, drags "
            "solve locally (the far field holds), brushes are off; no reachable band is stored"
        )

    def solve_record(self) -> dict[str, object]:
        """Return the solve's fields of an edit record: the lifted ridge, its scale, the method and the partition."""
        return {
            "bias": LIFTED_EDIT_BIAS,
            "ridge": DEFAULT_LIFTED_RIDGE,
            "ridge_scale": "lambda_max",
            "method": "cholesky",
            "lift": lift_record(self.model),
        }

    def propose(self, head: int, theta: NDArray[np.float64], target: Shape) -> tuple[EditResult, NDArray[np.float64]]:
        """Return the one-shot lifted edit from ``theta`` toward ``target`` and its update with the bias appended."""
        session = self.session
        current = session.features.matvec(theta[:-1]) + float(theta[-1])
        result = session.solve(shape_target(target, session.X, current), head)
        return result, np.r_[result.delta, 0.0]
