"""Named, seeded sampling distributions mu over the normalized domain [-1, 1]^3.

- ``SurfaceSampling()``: uniform (area-weighted) points on the shape's surface mesh.
- ``BandSampling(width, profile)``: surface points pushed along their face normal by an offset t.
  ``profile="gaussian"`` (default) draws t ~ N(0, width^2): width is the standard deviation.
  ``profile="uniform"`` draws t ~ U(-width, width), so every point lies within ``width`` of the
  surface: |sdf(x)| <= width. Thin bands (width ~ 0.002-0.02) concentrate on the zero level set;
  thick bands (~ 0.1-0.3) reach well into the volume. Points pushed outside [-1, 1]^3 are
  clipped onto the box.
- ``VolumetricSampling()``: uniform in the box [-1, 1]^3.
- ``MixtureSampling(parts)``: a weighted mix; each part draws a fixed share of the points
  (``round`` of weight x N, the remainder to the first part), from its own child seed.
  Written as text (:func:`parse_distribution`), the weights must sum to 1.

The same (shape, distribution, n, seed) always gives the same points.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from genie_inr.errors import GenieInputError
from genie_inr.shapes import Shape

DOMAIN_LOW, DOMAIN_HIGH = -1.0, 1.0

#: Widest band (standard deviation or half-width): the diagonal of the box [-1, 1]^3. A wider band puts nearly
#: every point on the box's faces, and a huge one overflows the offsets to inf (points of NaN).
MAX_BAND_WIDTH = 2.0 * np.sqrt(3.0)
#: How far from 1 the weights of a mixture written as text may sum (rounding of decimal fractions).
WEIGHT_SUM_TOLERANCE = 1e-9


def _number(x: float) -> str:
    """Return x as text that reads back as exactly x: ``%g`` when that is exact, else the shortest repr."""
    short = f"{x:g}"
    return short if float(short) == x else repr(float(x))


def _generator(seed: int | np.random.SeedSequence) -> np.random.Generator:
    return np.random.default_rng(seed)


def surface_points_with_normals(
    V: NDArray[np.float64], F: NDArray[np.int64], n: int, seed: int | np.random.SeedSequence
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return n points (n, 3) uniform on the mesh surface and their unit face normals (n, 3)."""
    rng = _generator(seed)
    tri = V[F]
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    double_area = np.linalg.norm(cross, axis=1)
    total = double_area.sum()
    if not total > 0.0:
        raise GenieInputError("mesh has zero surface area")
    face = rng.choice(len(F), size=n, p=double_area / total)
    u, v = rng.random(n), rng.random(n)
    flip = u + v > 1.0
    u[flip], v[flip] = 1.0 - u[flip], 1.0 - v[flip]
    t = tri[face]
    P = t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0])
    normals = cross[face] / np.maximum(double_area[face], 1e-300)[:, None]
    return P, normals


@dataclass(frozen=True)
class SurfaceSampling:
    """Uniform points on the surface."""

    def sample(self, shape: Shape, n: int, seed: int | np.random.SeedSequence) -> NDArray[np.float64]:
        """Return n points (n, 3)."""
        P, _ = surface_points_with_normals(shape.V, shape.F, n, seed)
        return P

    def describe(self) -> str:
        """Return the distribution in the syntax :func:`parse_distribution` reads."""
        return "surface"


@dataclass(frozen=True)
class BandSampling:
    """Points offset from the surface along the normal (see module docstring)."""

    width: float
    profile: str = "gaussian"

    def __post_init__(self) -> None:
        if not (np.isfinite(self.width) and 0.0 < self.width <= MAX_BAND_WIDTH):
            raise GenieInputError(
                f"band width must be a positive number of at most {MAX_BAND_WIDTH:.4g} (the box's diagonal), "
                f"got {self.width}"
            )
        if self.profile not in ("gaussian", "uniform"):
            raise GenieInputError(f"band profile must be 'gaussian' or 'uniform', got '{self.profile}'")

    def sample(self, shape: Shape, n: int, seed: int | np.random.SeedSequence) -> NDArray[np.float64]:
        """Return n points (n, 3)."""
        ss = np.random.SeedSequence(seed) if isinstance(seed, int) else seed
        surf_seed, offset_seed = ss.spawn(2)
        P, N = surface_points_with_normals(shape.V, shape.F, n, surf_seed)
        rng = _generator(offset_seed)
        if self.profile == "gaussian":
            t = rng.normal(0.0, self.width, size=n)
        else:
            t = rng.uniform(-self.width, self.width, size=n)
        return np.clip(P + t[:, None] * N, DOMAIN_LOW, DOMAIN_HIGH)

    def describe(self) -> str:
        """Return the distribution in the syntax :func:`parse_distribution` reads."""
        return f"band:{_number(self.width)}" + ("" if self.profile == "gaussian" else ":uniform")


@dataclass(frozen=True)
class VolumetricSampling:
    """Uniform points in the box [-1, 1]^3."""

    def sample(self, shape: Shape, n: int, seed: int | np.random.SeedSequence) -> NDArray[np.float64]:
        """Return n points (n, 3)."""
        return _generator(seed).uniform(DOMAIN_LOW, DOMAIN_HIGH, size=(n, 3))

    def describe(self) -> str:
        """Return the distribution in the syntax :func:`parse_distribution` reads."""
        return "volumetric"


@dataclass(frozen=True)
class MixtureSampling:
    """A weighted mixture of distributions; weights need not sum to 1 (each part draws weight / sum of the points)."""

    parts: tuple[tuple[float, Distribution], ...]

    def __post_init__(self) -> None:
        if not self.parts:
            raise GenieInputError("a mixture needs at least one part")
        if any(not (np.isfinite(w) and w > 0.0) for w, _ in self.parts):
            raise GenieInputError("mixture weights must be positive numbers")
        if not np.isfinite(sum(w for w, _ in self.parts)):
            raise GenieInputError("mixture weights must have a finite sum")

    def counts(self, n: int) -> list[int]:
        """Return the number of points each part draws, summing to n."""
        w = np.array([w for w, _ in self.parts], dtype=np.float64)
        c = np.round(w / w.sum() * n).astype(int)
        c[0] += n - int(c.sum())
        if c[0] < 0:
            raise GenieInputError(f"cannot split {n} points over {len(self.parts)} mixture parts")
        return [int(x) for x in c]

    def sample(self, shape: Shape, n: int, seed: int | np.random.SeedSequence) -> NDArray[np.float64]:
        """Return n points (n, 3), the parts' points stacked in order."""
        ss = np.random.SeedSequence(seed) if isinstance(seed, int) else seed
        seeds = ss.spawn(len(self.parts))
        chunks = [d.sample(shape, k, s) for (_, d), k, s in zip(self.parts, self.counts(n), seeds, strict=True)]
        return np.concatenate(chunks, axis=0)

    def describe(self) -> str:
        """Return the distribution in the syntax :func:`parse_distribution` reads.

        Weights that do not sum to 1 are divided by their sum, so the text reads back as the same distribution.
        """
        total = sum(w for w, _ in self.parts)
        scale = 1.0 if abs(total - 1.0) <= WEIGHT_SUM_TOLERANCE else total
        return "+".join(f"{_number(w / scale)}*{d.describe()}" for w, d in self.parts)


Distribution = SurfaceSampling | BandSampling | VolumetricSampling | MixtureSampling


def distribution_needs_surface(distribution: Distribution) -> bool:
    """True when the distribution samples around a surface (it has surface or band parts)."""
    if isinstance(distribution, MixtureSampling):
        return any(distribution_needs_surface(d) for _, d in distribution.parts)
    return not isinstance(distribution, VolumetricSampling)


def parse_distribution(text: str) -> Distribution:
    """Parse a distribution from text.

    Syntax: ``surface``, ``volumetric``, ``band:WIDTH`` or ``band:WIDTH:uniform``, and
    mixtures ``W*DIST+W*DIST`` such as ``0.5*band:0.02+0.5*volumetric``. The names
    ``thin-band`` (band:0.01) and ``thick-band`` (band:0.1) are shorthands. A band's width is
    positive and at most :data:`MAX_BAND_WIDTH`; a mixture's weights are positive and sum to 1
    (within :data:`WEIGHT_SUM_TOLERANCE`), and its parts are not mixtures.

    Raises
    ------
    GenieInputError
        For anything else (an unknown name, a width or weight that is not a finite number in range,
        weights such as ``0.5*surface+0.6*volumetric`` whose sum is not 1).

    Examples
    --------
    >>> parse_distribution("0.3*surface+0.7*band:0.05")
    MixtureSampling(parts=((0.3, SurfaceSampling()), (0.7, BandSampling(width=0.05, profile='gaussian'))))
    """
    text = text.strip()
    if "+" in text or "*" in text:
        parts: list[tuple[float, Distribution]] = []
        for term in text.split("+"):
            weight, sep, rest = term.partition("*")
            if not sep or "*" in rest:
                raise GenieInputError(f"mixture term '{_short(term)}' must read WEIGHT*DISTRIBUTION")
            try:
                w = float(weight)
            except ValueError as exc:
                raise GenieInputError(f"mixture weight '{_short(weight)}' is not a number") from exc
            if not (np.isfinite(w) and w > 0.0):
                raise GenieInputError(f"mixture weight '{_short(weight)}' must be a positive finite number")
            parts.append((w, parse_distribution(rest)))
        total = float(np.sum([w for w, _ in parts]))
        if not abs(total - 1.0) <= WEIGHT_SUM_TOLERANCE:
            terms = " + ".join(_number(w) for w, _ in parts)
            got = terms if len(parts) == 1 else f"{_short(terms, 120)} = {total:.10g}"
            raise GenieInputError(f"mixture weights must sum to 1, got {got} in '{_short(text)}'")
        return MixtureSampling(tuple(parts))
    if text == "surface":
        return SurfaceSampling()
    if text == "volumetric":
        return VolumetricSampling()
    if text == "thin-band":
        return BandSampling(0.01)
    if text == "thick-band":
        return BandSampling(0.1)
    if text.startswith("band:"):
        fields = text.split(":")
        if len(fields) > 3:
            raise GenieInputError(f"band '{_short(text)}' must read band:WIDTH or band:WIDTH:uniform")
        try:
            width = float(fields[1])
        except ValueError as exc:
            raise GenieInputError(f"band width '{_short(fields[1])}' is not a number") from exc
        profile = fields[2] if len(fields) > 2 else "gaussian"
        return BandSampling(width, _short(profile))
    raise GenieInputError(
        f"unknown sampling distribution '{_short(text)}': use surface, volumetric, band:WIDTH[:uniform], "
        "thin-band, thick-band, or a mixture W*DIST+W*DIST"
    )


def _short(text: str, limit: int = 60) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


def sample_points(
    shape: Shape, distribution: Distribution, n: int, seed: int | np.random.SeedSequence = 0
) -> NDArray[np.float64]:
    """Return n points (n, 3) drawn from ``distribution`` around ``shape``, in the normalized frame."""
    if n <= 0:
        raise GenieInputError(f"number of sample points must be positive, got {n}")
    return distribution.sample(shape, int(n), seed)


def sample_points_with_sdf(
    shape: Shape, distribution: Distribution, n: int, seed: int = 0
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return n points (n, 3) and the ground-truth SDF (n,) of ``shape`` at them."""
    X = sample_points(shape, distribution, n, seed)
    return X, shape.signed_distance(X)
