"""The head being edited at a session's samples: its parameters theta, the model they make, its SDF gradients.

:class:`EditedHead` is what the drag and brush builders of the plain and the lifted model share
(:class:`~genie_inr.edit.StrokeTargets`, :class:`~genie_inr.lift.LiftedDragEditor`): the head's parameters,
:meth:`EditedHead.rebase` to edit from another theta (an editor's current shape), and grad f at the samples
by autograd, computed once per theta. A subclass drops its own theta-dependent caches in
:meth:`EditedHead.forget_theta`.
"""

from __future__ import annotations

import time
from typing import Generic, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError
from genie_inr.model import EditableModel, head_parameters, sdf_and_gradient, with_head_parameters

M = TypeVar("M", bound=EditableModel)


class EditedHead(Generic[M]):
    """Head ``head`` of ``model`` (of type M) at the samples ``X`` (N, 3), edited from theta.

    ``bias``: whether theta ends with the head's bias.

    Attributes
    ----------
    theta : the parameters edits start from; the head's trained ones until :meth:`rebase`.
    model : ``model`` with theta in head ``head``.
    seconds_gradients : time of the last gradient computation.
    """

    def __init__(self, model: M, X: NDArray[np.float64], head: int, bias: bool) -> None:
        self.head = head
        self.bias = bias
        self.theta = head_parameters(model, head, bias)
        self.model = model
        self.seconds_gradients = 0.0
        self._trained = model
        self._samples = X
        self._gradients: NDArray[np.float64] | None = None

    def rebase(self, theta: ArrayLike) -> None:
        """Edit from ``theta`` instead of the head's trained parameters (an editor's current shape).

        What depends on theta is dropped (:meth:`forget_theta`) and recomputed on first use; what depends
        only on the samples stays. The same theta again costs nothing.
        """
        t = np.asarray(theta, dtype=np.float64)
        if t.shape != self.theta.shape:
            raise GenieInputError(f"theta has shape {t.shape}, expected {self.theta.shape}")
        if np.array_equal(t, self.theta):
            return
        self.theta = t.copy()
        self.model = with_head_parameters(self._trained, self.head, t, self.bias)
        self.forget_theta()

    def forget_theta(self) -> None:
        """Drop what was computed from the previous theta (a subclass extends this with its own caches)."""
        self._gradients = None

    @property
    def gradients(self) -> NDArray[np.float64]:
        """(N, 3) grad f of the head at the samples, by autograd on first use."""
        if self._gradients is None:
            t0 = time.perf_counter()
            _, self._gradients = sdf_and_gradient(self.model, self._samples, self.head)
            self.seconds_gradients = time.perf_counter() - t0
        return self._gradients
