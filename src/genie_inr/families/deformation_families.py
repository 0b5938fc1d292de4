"""Deformation families: named low-order displacement modes of the analytic base shapes.

Each family deforms a fine mesh of its base shape by a smooth map p -> p + A * s * u_k(p), where
``s = 0.9`` is the shape's size (its longest half-extent in the normalized frame), ``A`` the
amplitude, and each mode's displacement u_k is scaled to a maximum length of 1 over the base mesh's
vertices: an amplitude A moves the surface by at most A * 0.9. Combinations add displacements. The
deformed mesh keeps the base mesh's connectivity, and its ground-truth SDF is the winding-signed
distance to it (:func:`genie_inr.shapes.mesh_signed_distance`).

- **sphere** (radius 0.9): radial displacement by real spherical harmonics, u = Y_lm(p/|p|) p/|p|.
- **ellipsoid** (semi-axes 0.9, 0.6, 0.45): the same harmonics on its parameter sphere, applied along
  the ray from the centre: p -> p (1 + A Y_lm / max|Y_lm|).
- **torus** (ring 0.6, tube 0.3, axis z), in ring angle theta and tube angle phi, along the tube's
  normal: ``breathing`` (1: the tube radius grows by A * 0.9 exactly), ``ovalize2`` (cos 2 theta),
  ``tube-ovalize`` (cos 2 phi), ``corrugate`` (cos 3 theta cos phi), ``twist`` (cos 2 (phi - theta):
  a tube ovalization that turns once around the ring); untrained extras ``ovalize3`` (cos 3 theta),
  ``ripple`` (cos 4 theta cos 2 phi).
- **cylinder** (radius 0.5, half-height 0.9, axis z), radial in the xy-plane by a factor
  1 + A * 0.9 * d(theta, z) / 0.5 (caps scale with their rim): ``breathing`` (1), ``ovalize2``
  (cos 2 theta), ``bulge`` (cos(pi z / 1.8), zero at the caps), ``corrugate`` (cos 2 theta sin(pi z / 0.9)),
  ``twist`` (cos(2 theta - pi z / 1.8): a helical ovalization); extras ``ovalize3`` (cos 3 theta),
  ``bulge2`` (cos(3 pi z / 1.8)).
- **sheet** (plate 1.8 x 1.8 x 0.2): vertical shear z -> z + A * 0.9 * w(x, y), thickness kept:
  ``bend-x`` ((x/0.9)^2), ``bend-y`` ((y/0.9)^2), ``saddle`` (x y / 0.81), ``wave-x`` (sin(pi x / 0.9)),
  ``dome`` (cos(pi x / 1.8) cos(pi y / 1.8)); extras ``wave-y`` (sin(pi y / 0.9)), ``wave-xy``
  (sin(pi x / 0.9) sin(pi y / 0.9)).

The first five modes of each family are the *trained* ones (`genie-inr fit --family`); the rest are
untrained modes of the same family, for testing whether enrichment generalizes.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import NDArray

from genie_inr.errors import GenieInputError
from genie_inr.families.defaults import DEFAULT_FAMILY_AMPLITUDE
from genie_inr.families.spherical_harmonics import real_spherical_harmonic
from genie_inr.shapes import Shape, make_shape

SIZE = 0.9

Displacement = Callable[[NDArray[np.float64]], NDArray[np.float64]]


@dataclass(frozen=True)
class DeformationFamily:
    """A base shape with named displacement modes (see the module docstring)."""

    name: str
    base_mesh: Callable[[], tuple[NDArray[np.float64], NDArray[np.int64]]]
    modes: dict[str, Displacement]
    trained: tuple[str, ...]

    @property
    def untrained(self) -> tuple[str, ...]:
        """The modes not among the trained five."""
        return tuple(m for m in self.modes if m not in self.trained)


def _unit_max(u: NDArray[np.float64]) -> NDArray[np.float64]:
    peak = float(np.max(np.linalg.norm(u, axis=1)))
    return u / peak if peak > 0 else u


def _fine(m: trimesh.Trimesh, max_edge: float) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    V, F = trimesh.remesh.subdivide_to_size(m.vertices, m.faces, max_edge=max_edge)
    return np.asarray(V, dtype=np.float64), np.asarray(F, dtype=np.int64)


def _sphere_mesh() -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    s = make_shape("sphere")
    return s.V, s.F


def _ellipsoid_mesh() -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    s = make_shape("ellipsoid")
    return s.V, s.F


def _torus_mesh() -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    s = make_shape("torus")
    return s.V, s.F


def _cylinder_mesh() -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    return _fine(trimesh.creation.cylinder(radius=0.5, height=1.8, sections=96), 0.05)


def _sheet_mesh() -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    return _fine(trimesh.creation.box(extents=(1.8, 1.8, 0.2)), 0.03)


def _harmonic(l: int, m: int) -> Displacement:  # noqa: E741
    def u(V: NDArray[np.float64]) -> NDArray[np.float64]:
        return real_spherical_harmonic(l, m, V)[:, None] * V / np.linalg.norm(V, axis=1, keepdims=True)

    return u


def _harmonic_on_ray(l: int, m: int) -> Displacement:  # noqa: E741
    def u(V: NDArray[np.float64]) -> NDArray[np.float64]:
        return real_spherical_harmonic(l, m, V / np.asarray([0.9, 0.6, 0.45]))[:, None] * V

    return u


def _torus_mode(d: Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]]) -> Displacement:
    def u(V: NDArray[np.float64]) -> NDArray[np.float64]:
        theta = np.arctan2(V[:, 1], V[:, 0])
        ring = np.stack([0.6 * np.cos(theta), 0.6 * np.sin(theta), np.zeros(len(V))], axis=1)
        tube = V - ring
        normal = tube / np.linalg.norm(tube, axis=1, keepdims=True)
        phi = np.arctan2(V[:, 2], np.hypot(V[:, 0], V[:, 1]) - 0.6)
        return d(theta, phi)[:, None] * normal

    return u


def _cylinder_mode(d: Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]]) -> Displacement:
    def u(V: NDArray[np.float64]) -> NDArray[np.float64]:
        theta = np.arctan2(V[:, 1], V[:, 0])
        radial = np.zeros_like(V)
        radial[:, :2] = V[:, :2] / 0.5  # caps scale with their rim; the side moves by d
        return d(theta, V[:, 2])[:, None] * radial

    return u


def _sheet_mode(w: Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]]) -> Displacement:
    def u(V: NDArray[np.float64]) -> NDArray[np.float64]:
        out = np.zeros_like(V)
        out[:, 2] = w(V[:, 0], V[:, 1])
        return out

    return u


_PI = np.pi
FAMILIES: dict[str, DeformationFamily] = {
    "sphere": DeformationFamily(
        "sphere",
        _sphere_mesh,
        {f"Y{d},{m}": _harmonic(d, m) for d, m in [(2, 0), (2, 2), (3, 0), (2, 1), (3, 2), (3, 3), (4, 0), (2, -2)]},
        ("Y2,0", "Y2,2", "Y3,0", "Y2,1", "Y3,2"),
    ),
    "ellipsoid": DeformationFamily(
        "ellipsoid",
        _ellipsoid_mesh,
        {f"Y{d},{m}": _harmonic_on_ray(d, m) for d, m in [(2, 0), (2, 2), (3, 0), (2, 1), (3, 2), (3, 3), (4, 0)]},
        ("Y2,0", "Y2,2", "Y3,0", "Y2,1", "Y3,2"),
    ),
    "torus": DeformationFamily(
        "torus",
        _torus_mesh,
        {
            "breathing": _torus_mode(lambda t, p: np.ones_like(t)),
            "ovalize2": _torus_mode(lambda t, p: np.cos(2 * t)),
            "tube-ovalize": _torus_mode(lambda t, p: np.cos(2 * p)),
            "corrugate": _torus_mode(lambda t, p: np.cos(3 * t) * np.cos(p)),
            "twist": _torus_mode(lambda t, p: np.cos(2 * (p - t))),
            "ovalize3": _torus_mode(lambda t, p: np.cos(3 * t)),
            "ripple": _torus_mode(lambda t, p: np.cos(4 * t) * np.cos(2 * p)),
        },
        ("breathing", "ovalize2", "tube-ovalize", "corrugate", "twist"),
    ),
    "cylinder": DeformationFamily(
        "cylinder",
        _cylinder_mesh,
        {
            "breathing": _cylinder_mode(lambda t, z: np.ones_like(t)),
            "ovalize2": _cylinder_mode(lambda t, z: np.cos(2 * t)),
            "bulge": _cylinder_mode(lambda t, z: np.cos(_PI * z / 1.8)),
            "corrugate": _cylinder_mode(lambda t, z: np.cos(2 * t) * np.sin(_PI * z / 0.9)),
            "twist": _cylinder_mode(lambda t, z: np.cos(2 * t - _PI * z / 1.8)),
            "ovalize3": _cylinder_mode(lambda t, z: np.cos(3 * t)),
            "bulge2": _cylinder_mode(lambda t, z: np.cos(3 * _PI * z / 1.8)),
        },
        ("breathing", "ovalize2", "bulge", "corrugate", "twist"),
    ),
    "sheet": DeformationFamily(
        "sheet",
        _sheet_mesh,
        {
            "bend-x": _sheet_mode(lambda x, y: (x / 0.9) ** 2),
            "bend-y": _sheet_mode(lambda x, y: (y / 0.9) ** 2),
            "saddle": _sheet_mode(lambda x, y: x * y / 0.81),
            "wave-x": _sheet_mode(lambda x, y: np.sin(_PI * x / 0.9)),
            "dome": _sheet_mode(lambda x, y: np.cos(_PI * x / 1.8) * np.cos(_PI * y / 1.8)),
            "wave-y": _sheet_mode(lambda x, y: np.sin(_PI * y / 0.9)),
            "wave-xy": _sheet_mode(lambda x, y: np.sin(_PI * x / 0.9) * np.sin(_PI * y / 0.9)),
        },
        ("bend-x", "bend-y", "saddle", "wave-x", "dome"),
    ),
}


def deformation_family(name: str) -> DeformationFamily:
    """Return the named family: sphere, ellipsoid, torus, cylinder or sheet."""
    if name not in FAMILIES:
        raise GenieInputError(f"unknown deformation family '{name}': use one of {', '.join(FAMILIES)}")
    return FAMILIES[name]


@functools.cache
def _base(name: str) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    return FAMILIES[name].base_mesh()


@functools.cache
def _unit_displacement(family: str, mode: str) -> NDArray[np.float64]:
    V, _ = _base(family)
    return _unit_max(FAMILIES[family].modes[mode](V))


def describe_combination(family: str, combination: dict[str, float]) -> str:
    """Return a head name such as ``torus+0.1*breathing-0.05*twist``."""
    return family + "".join(f"{a:+g}*{m}" for m, a in combination.items())


def deformed_shape(family: str, combination: dict[str, float]) -> Shape:
    """Return the family's base shape displaced by sum_k A_k * 0.9 * u_k, as a mesh shape.

    ``combination`` maps mode names to amplitudes (units of the shape's size); {} is the base.
    """
    fam = deformation_family(family)
    V, F = _base(family)
    D = np.zeros_like(V)
    for mode, amplitude in combination.items():
        if mode not in fam.modes:
            raise GenieInputError(f"family '{family}' has no mode '{mode}': use one of {', '.join(fam.modes)}")
        D += amplitude * SIZE * _unit_displacement(family, mode)
    return Shape(describe_combination(family, combination), V + D, F)


def family_training_shapes(family: str, num_heads: int, amplitude: float = DEFAULT_FAMILY_AMPLITUDE) -> list[Shape]:
    """Return the base shape and its first ``num_heads - 1`` trained modes at ``amplitude``: one shape per head."""
    fam = deformation_family(family)
    if not 1 <= num_heads <= len(fam.trained) + 1:
        raise GenieInputError(f"family '{family}' trains 1..{len(fam.trained) + 1} heads, got {num_heads}")
    return [deformed_shape(family, {})] + [deformed_shape(family, {m: amplitude}) for m in fam.trained[: num_heads - 1]]
