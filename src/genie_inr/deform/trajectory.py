"""A brush deformation and its trajectory: T meshes from the input (t = 0) to the full edit (t = 1).

Every step moves the vertices only, so all meshes share the input's faces and per-vertex
correspondence holds along the sequence. Step k of T is at t_k = k / (T - 1):

- grab, scale: V + t u(V), the Kelvinlet displacement scaled by t (its centre moves by t * move);
- twist, bend: rotation by t times the full per-vertex angle, the exact flow of the rotation field.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.deform.bend import bent_points
from genie_inr.deform.defaults import BRUSHES, DEFAULT_POISSON_RATIO
from genie_inr.deform.kelvinlets import grab_displacement, scale_displacement, twist_angles
from genie_inr.deform.region import ball_weights
from genie_inr.deform.rotation import rotated_points, unit_axis
from genie_inr.errors import GenieInputError

#: The brushes that are displacement fields (Kelvinlets), where the others rotate points.
KELVINLET_FIELDS = ("grab", "scale")
MIN_STEPS = 2

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Deformation:
    """One brush stroke, in the mesh's own frame.

    Attributes
    ----------
    brush : "grab", "twist", "scale" or "bend".
    center : brush centre (Kelvinlets) or centre of the bent region's ball (bend).
    radius : Kelvinlet regularization radius eps, or the bent ball's radius.
    move : grab only: the displacement of the centre.
    angle_degrees : twist and bend: the full rotation angle, right-handed about ``axis``.
    axis : twist and bend: rotation axis.
    factor : scale only: the scale of the centre's neighbourhood.
    poisson_ratio : grab and scale: the material's Poisson ratio nu in (-1, 0.5].
    biscale : Kelvinlets: use the bi-scale field, decaying as 1 / |r|^3.
    hinge : bend only: a point of the hinge line; None means ``center``.
    falloff : bend only: width of the smooth falloff outside the ball (or around a selection);
        None means ``radius / 2``.
    """

    brush: str
    center: Vec3
    radius: float
    move: Vec3 | None = None
    angle_degrees: float | None = None
    axis: Vec3 | None = None
    factor: float | None = None
    poisson_ratio: float = DEFAULT_POISSON_RATIO
    biscale: bool = False
    hinge: Vec3 | None = None
    falloff: float | None = None

    def __post_init__(self) -> None:
        if self.brush not in BRUSHES:
            raise GenieInputError(f"unknown brush '{self.brush}': use one of {', '.join(BRUSHES)}")
        needed = {"grab": ("move",), "twist": ("angle_degrees", "axis"), "scale": ("factor",)}
        needed["bend"] = ("angle_degrees", "axis")
        flags = {"move": "--move", "angle_degrees": "--angle", "axis": "--axis", "factor": "--factor"}
        for name in needed[self.brush]:
            if getattr(self, name) is None:
                raise GenieInputError(f"the {self.brush} brush needs {flags[name]}")
        for name in set(flags) - set(needed[self.brush]):
            if getattr(self, name) is not None:
                raise GenieInputError(f"{flags[name]} does not apply to the {self.brush} brush")
        if self.brush != "bend" and (self.hinge is not None or self.falloff is not None):
            raise GenieInputError(f"--hinge and --falloff apply to the bend brush (or a selection), not {self.brush}")
        if self.falloff is not None and not (self.falloff > 0.0 and np.isfinite(self.falloff)):
            raise GenieInputError(f"falloff must be a positive number, got {self.falloff}")
        if self.axis is not None:
            unit_axis(self.axis)
        if not (self.radius > 0.0 and np.isfinite(self.radius)):
            raise GenieInputError(f"radius must be a positive number, got {self.radius}")

    @property
    def bend_falloff(self) -> float:
        """The falloff width a bend uses."""
        return self.radius / 2.0 if self.falloff is None else self.falloff

    def region_weights(self, V: ArrayLike) -> NDArray[np.float64]:
        """Return the weights (n,) of the centre-and-radius region: the ball for a bend, 1 for a Kelvinlet."""
        if self.brush == "bend":
            return ball_weights(V, self.center, self.radius, self.bend_falloff)
        return np.ones(len(np.asarray(V)))

    def deformed_vertices(self, V: ArrayLike, t: float, weights: ArrayLike | None = None) -> NDArray[np.float64]:
        """Return the vertices (n, 3) at trajectory time t (0: V itself, 1: the full stroke).

        ``weights`` (n,) in [0, 1] restricts the stroke to a region (a vertex selection); None
        uses :meth:`region_weights`. A Kelvinlet's displacement or angle is multiplied by them.
        """
        P = np.asarray(V, dtype=np.float64)
        w = self.region_weights(P) if weights is None else _checked_weights(weights, len(P))
        with _overflow_refused(self.brush, len(P)):
            if self.brush in KELVINLET_FIELDS:
                moved = P + t * w[:, None] * self._kelvinlet_field(P)
            else:
                assert self.angle_degrees is not None and self.axis is not None
                angle = np.deg2rad(self.angle_degrees) * t
                if self.brush == "twist":
                    moved = rotated_points(
                        P, self.center, self.axis, w * twist_angles(P, self.center, self.radius, angle, self.biscale)
                    )
                else:
                    moved = bent_points(P, self.center if self.hinge is None else self.hinge, self.axis, angle, w)
        return _checked_finite(moved, self.brush, "moves {bad} of {n} points to a non-finite position")

    def displacement(self, V: ArrayLike, weights: ArrayLike | None = None) -> NDArray[np.float64]:
        """Return u (n, 3) = the full stroke (t = 1) at V minus V, as :meth:`deformed_vertices` has it.

        A grab or scale Kelvinlet is a displacement field: u is the field itself (times ``weights``,
        when given), not a difference of moved and unmoved points, so it costs one pass less and
        carries no cancellation. Twist and bend move points by a rotation: u is that difference.
        """
        P = np.asarray(V, dtype=np.float64)
        if self.brush not in KELVINLET_FIELDS:
            with _overflow_refused(self.brush, len(P)):
                u = self.deformed_vertices(P, 1.0, weights) - P
            return _checked_finite(u, self.brush, "displaces {bad} of {n} points by a non-finite amount")
        with _overflow_refused(self.brush, len(P)):
            u = self._kelvinlet_field(P)
            if weights is not None:  # a Kelvinlet's own region weighs 1 everywhere
                u = _checked_weights(weights, len(P))[:, None] * u
        return _checked_finite(u, self.brush, "displaces {bad} of {n} points by a non-finite amount")

    def _kelvinlet_field(self, P: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return the grab or scale Kelvinlet's displacement (n, 3) at P, unweighted."""
        if self.brush == "grab":
            assert self.move is not None
            return grab_displacement(P, self.center, self.radius, self.move, self.poisson_ratio, self.biscale)
        assert self.factor is not None
        return scale_displacement(P, self.center, self.radius, self.factor, self.poisson_ratio, self.biscale)

    def in_frame(self, origin: ArrayLike, scale: float) -> Deformation:
        """Return the same stroke seen in the frame x' = (x - origin) * scale (a translation and uniform scale).

        Points (centre, hinge) map like x, lengths (radius, move, falloff) scale by ``scale``; angles,
        axes, the scale factor and the material stay. Every brush is covariant under such a map, so
        ``d.in_frame(o, s).deformed_vertices((V - o) * s, t) == (d.deformed_vertices(V, t) - o) * s``.
        """
        if not (np.isfinite(scale) and scale > 0.0):
            raise GenieInputError(f"frame scale must be a positive number, got {scale}")
        o = np.asarray(origin, dtype=np.float64)

        def point(p: Vec3 | None) -> Vec3 | None:
            return None if p is None else _vec3((np.asarray(p, dtype=np.float64) - o) * scale)

        return replace(
            self,
            center=_vec3((np.asarray(self.center, dtype=np.float64) - o) * scale),
            radius=self.radius * scale,
            move=None if self.move is None else _vec3(np.asarray(self.move, dtype=np.float64) * scale),
            hinge=point(self.hinge),
            falloff=None if self.falloff is None else self.falloff * scale,
        )

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-ready dict of the stroke."""
        return asdict(self)


def _vec3(a: NDArray[np.float64]) -> Vec3:
    return (float(a[0]), float(a[1]), float(a[2]))


def trajectory_times(steps: int) -> list[float]:
    """Return t_k = k / (steps - 1), k = 0 .. steps - 1: from the input (0) to the full stroke (1)."""
    if steps < MIN_STEPS:
        raise GenieInputError(f"steps must be at least {MIN_STEPS} (the input and the full deformation), got {steps}")
    return [k / (steps - 1) for k in range(steps)]


def deformation_sequence(
    V: ArrayLike, deformation: Deformation, steps: int, weights: ArrayLike | None = None
) -> list[NDArray[np.float64]]:
    """Return the vertices of ``steps`` meshes (each (n, 3)) at :func:`trajectory_times`, all at once.

    It holds ``steps`` copies of the vertices; :func:`deformation_steps` yields the same arrays one at a time.

    Examples
    --------
    >>> d = Deformation("grab", (0.0, 0.0, 0.0), 0.5, move=(0.0, 0.0, 0.2))
    >>> seq = deformation_sequence([[0.0, 0.0, 0.0]], d, 3)
    >>> [round(float(v[0, 2]), 12) for v in seq]
    [0.0, 0.1, 0.2]
    """
    return list(deformation_steps(V, deformation, steps, weights))


def deformation_steps(
    V: ArrayLike, deformation: Deformation, steps: int, weights: ArrayLike | None = None
) -> Iterator[NDArray[np.float64]]:
    """Yield the vertices (n, 3) of each of ``steps`` meshes at :func:`trajectory_times`, one at a time.

    The full stroke (t = 1) is computed and checked first, so a stroke whose result is not finite is refused
    (GenieInputError) before the first step is yielded and a caller that writes each step as it comes writes
    nothing; after that only the full stroke and the current step are held, whatever ``steps`` is. The steps
    and the count are checked before it returns.

    Examples
    --------
    >>> d = Deformation("grab", (0.0, 0.0, 0.0), 0.5, move=(0.0, 0.0, 0.2))
    >>> [round(float(v[0, 2]), 12) for v in deformation_steps([[0.0, 0.0, 0.0]], d, 3)]
    [0.0, 0.1, 0.2]
    """
    times = trajectory_times(steps)
    P = np.asarray(V, dtype=np.float64)
    full = deformation.deformed_vertices(P, 1.0, weights)

    def each() -> Iterator[NDArray[np.float64]]:
        for t in times[:-1]:
            yield deformation.deformed_vertices(P, t, weights)
        yield full

    return each()


@contextmanager
def _overflow_refused(brush: str, n: int) -> Iterator[None]:
    """Turn Python's float overflow (``eps ** 3`` of a huge radius) into the refusal of a non-finite result."""
    try:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
            yield
    except (OverflowError, ZeroDivisionError):
        raise GenieInputError(
            f"the {brush} brush's field overflows float64 at the {n} points: its radius, move or factor is out "
            "of proportion to them"
        ) from None


def _checked_finite(A: NDArray[np.float64], brush: str, what: str) -> NDArray[np.float64]:
    """Return ``A`` (n, 3) if every entry is finite; else raise GenieInputError, ``what`` saying how many are not."""
    finite = np.asarray(np.isfinite(A).all(axis=1))
    if not finite.all():
        bad = int(finite.size - np.count_nonzero(finite))
        raise GenieInputError(
            f"the {brush} brush {what.format(bad=bad, n=len(A))} (the result overflows float64): its radius, "
            "move or factor is out of proportion to the points"
        )
    return A


def _checked_weights(weights: ArrayLike, n: int) -> NDArray[np.float64]:
    """Return a region's weights (n,) as floats, or refuse another shape."""
    w = np.asarray(weights, dtype=np.float64)
    if w.shape != (n,):
        raise GenieInputError(f"weights have shape {w.shape}, expected ({n},)")
    return w


def largest_displacement(D: NDArray[np.float64]) -> float:
    """Return the largest Euclidean norm of the rows of D (n, 3), without overflow for rows near float64's limit.

    >>> largest_displacement(np.array([[3.0, 4.0, 0.0], [0.0, 1.0, 0.0]])), largest_displacement(np.full((1, 3), 1e300))
    (5.0, 1.7320508075688774e+300)
    """
    if len(D) == 0:
        return 0.0
    big = float(np.max(np.abs(D)))
    if big == 0.0 or not np.isfinite(big):
        return big
    value = big * float(np.max(np.linalg.norm(D / big, axis=1)))
    if not np.isfinite(value):
        raise GenieInputError(f"the largest vertex displacement overflows float64 ({big:.3g} along one axis)")
    return value
