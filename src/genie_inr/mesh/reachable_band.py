"""Which grid blocks the zero level set can reach while sliders and a blend move inside their ranges.

The editor's parameters form a box,

    theta = (1 - t) theta_a + t theta_b + sum_k a_k d_k,   t in [t_lo, t_hi],  |a_k| <= A_k,

and a last-layer field is linear in theta, so at each coarse corner x of a
:class:`~genie_inr.mesh.NarrowBandMesher`

    f(x) = f_a(x) + t (f_b(x) - f_a(x)) + sum_k a_k g_k(x)

is linear in (t, a) and its extremes over the box are exact and separable:
``lo = f_a + min(t_lo, t_hi) terms - sum_k A_k |g_k|``, ``hi`` likewise. The mesher's coarse test
activates a block when its 8 corners do not all exceed the margin in one sign
(:meth:`~genie_inr.mesh.NarrowBandMesher.blocks_near_zero`); with corner intervals in place of
values that test gives every block some theta in the box can activate. The fine pass also needs
the upper neighbours of active blocks, and the repair pass activates face neighbours, so the
reachable blocks are that set dilated by one block across faces and then by the upper neighbours.

The bound on the coarse test is exact for independent sliders. The repair pass can, for a field far
from an SDF, cascade further than one block; the mesher then evaluates those blocks through the
network (correct, and counted in ``RemeshStats.evaluated_blocks``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError
from genie_inr.mesh.block_classification import blocks_with_upper_neighbours, shifted_slices
from genie_inr.mesh.narrow_band import NarrowBandMesher

ROUNDING_SLACK = 1e-4
"""SDF units added to each corner interval: the mesher's float32 corner values round by far less."""


@dataclass(frozen=True)
class ParameterBox:
    """The parameters theta = (1 - t) anchor + t blend_anchor + sum_k a_k directions[k] the ranges allow.

    Attributes
    ----------
    anchor, blend_anchor : (D,) arrays
        theta at t = 0 and t = 1 with every a_k = 0.
    blend_range : (float, float)
        t_lo <= t_hi.
    directions : (k, D) array
        d_k, one row per slider.
    amplitudes : (k,) array
        A_k >= 0: slider k spans [-A_k, A_k].
    """

    anchor: NDArray[np.float64]
    blend_anchor: NDArray[np.float64]
    blend_range: tuple[float, float]
    directions: NDArray[np.float64]
    amplitudes: NDArray[np.float64]

    def __post_init__(self) -> None:
        for name in ("anchor", "blend_anchor", "directions", "amplitudes"):
            value = np.asarray(getattr(self, name), dtype=np.float64)
            if not np.all(np.isfinite(value)):
                raise GenieInputError(f"parameter box: {name} holds NaN or Inf values")
            object.__setattr__(self, name, value)
        D = len(self.anchor)
        ok = (
            self.anchor.ndim == 1
            and self.blend_anchor.shape == (D,)
            and self.directions.ndim == 2
            and self.directions.shape[1] == D
            and self.amplitudes.shape == (len(self.directions),)
            and self.blend_range[0] <= self.blend_range[1]
            and bool(np.all(self.amplitudes >= 0))
        )
        if not ok:
            raise GenieInputError("parameter box: anchors (D,), directions (k, D), amplitudes (k,) >= 0, t_lo <= t_hi")

    def with_amplitudes(self, amplitudes: ArrayLike) -> ParameterBox:
        """Return the same box with other slider half-widths (k,)."""
        return replace(self, amplitudes=np.asarray(amplitudes, dtype=np.float64))


def corner_value_bounds(
    corner_features: NDArray[np.floating], box: ParameterBox
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return (lo (n,), hi (n,)): the exact min and max of ``corner_features @ theta`` over theta in the box.

    Parameters
    ----------
    corner_features : (n, D) array
        Features of the points (the mesher's coarse corners).
    box : ParameterBox

    Examples
    --------
    >>> box = ParameterBox(np.array([1.0, 0.0]), np.array([0.0, 1.0]), (0.0, 1.0), np.eye(2), np.array([0.1, 0.0]))
    >>> lo, hi = corner_value_bounds(np.array([[1.0, 0.0], [2.0, 3.0]]), box)
    >>> lo.round(6).tolist(), hi.round(6).tolist()
    ([-0.1, 1.8], [1.1, 3.2])
    """
    H = np.asarray(corner_features, dtype=np.float64)
    fa = H @ box.anchor
    change = H @ box.blend_anchor - fa
    t_lo, t_hi = box.blend_range
    reach = np.abs(H @ box.directions.T) @ box.amplitudes
    lo = fa + np.minimum(t_lo * change, t_hi * change) - reach
    hi = fa + np.maximum(t_lo * change, t_hi * change) + reach
    return lo, hi


def reachable_blocks(mesher: NarrowBandMesher, box: ParameterBox) -> NDArray[np.int64]:
    """Return the flat indices (n,), sorted, of every block the mesher may need for some theta in the box.

    These are the blocks the coarse test can activate (from :func:`corner_value_bounds` on the
    mesher's corners), dilated by one block across faces for the repair pass and then by the
    upper neighbours whose nodes the active blocks' cells use.
    """
    lo, hi = corner_value_bounds(mesher.corner_features, box)
    active = mesher.blocks_near_zero(lo - ROUNDING_SLACK, hi + ROUNDING_SLACK)
    repaired = active.copy()
    for axis in range(3):
        upper, lower = shifted_slices(axis)
        repaired[lower] |= active[upper]
        repaired[upper] |= active[lower]
    return np.flatnonzero(blocks_with_upper_neighbours(repaired))
