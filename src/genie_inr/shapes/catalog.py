"""Named shapes: the analytic primitives, the bundled bunny, and mesh files.

``make_shape(name_or_path)`` is the single entry point the CLI and the studies use.
"""

from __future__ import annotations

import functools
import logging
import os
from collections.abc import Callable
from importlib import resources
from pathlib import Path

import numpy as np
import trimesh
from numpy.typing import NDArray
from skimage import measure

from genie_inr.errors import GenieInputError
from genie_inr.shapes import primitives
from genie_inr.shapes.mesh_io import MESH_SUFFIXES, load_mesh
from genie_inr.shapes.normalization import Normalization
from genie_inr.shapes.orientation import orient_faces
from genie_inr.shapes.shape import Shape

log = logging.getLogger(__name__)

#: Semi-axes of the bundled ellipsoid (normalized frame).
ELLIPSOID_SEMI_AXES = (0.9, 0.6, 0.45)
#: The genus-2 double torus: two tori around z, centred at x = +-0.4, ring 0.35, tube 0.15.
DOUBLE_TORUS_PARAMETERS = {"centre_offset": 0.4, "major_radius": 0.35, "minor_radius": 0.15}


def _data_file(name: str) -> Path:
    return Path(str(resources.files("genie_inr.shapes") / "data" / name))


def _sphere() -> Shape:
    m = trimesh.creation.icosphere(subdivisions=5, radius=0.9)
    return Shape("sphere", np.asarray(m.vertices), np.asarray(m.faces), exact_sdf=primitives.sphere_sdf)


def _torus() -> Shape:
    m = trimesh.creation.torus(major_radius=0.6, minor_radius=0.3, major_sections=128, minor_sections=64)
    return Shape("torus", np.asarray(m.vertices), np.asarray(m.faces), exact_sdf=primitives.torus_sdf)


def _cylinder() -> Shape:
    m = trimesh.creation.cylinder(radius=0.5, height=1.8, sections=128)
    return Shape("cylinder", np.asarray(m.vertices), np.asarray(m.faces), exact_sdf=primitives.capped_cylinder_sdf)


def _sheet() -> Shape:
    m = trimesh.creation.box(extents=(1.8, 1.8, 0.2))
    m = m.subdivide().subdivide().subdivide()
    return Shape("sheet", np.asarray(m.vertices), np.asarray(m.faces), exact_sdf=primitives.box_sdf)


def _ellipsoid() -> Shape:
    m = trimesh.creation.icosphere(subdivisions=5, radius=1.0)
    V = np.asarray(m.vertices) * np.asarray(ELLIPSOID_SEMI_AXES)
    return Shape("ellipsoid", V, np.asarray(m.faces, dtype=np.int64))


def double_torus_mesh(resolution: int = 192) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Return (V, F) of the genus-2 double torus: marching cubes of the union of two tori."""
    p = DOUBLE_TORUS_PARAMETERS
    g = np.linspace(-1.0, 1.0, resolution)
    X = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    offset = np.array([p["centre_offset"], 0.0, 0.0])
    d = np.minimum(
        primitives.torus_sdf(X - offset, p["major_radius"], p["minor_radius"]),
        primitives.torus_sdf(X + offset, p["major_radius"], p["minor_radius"]),
    )
    step = g[1] - g[0]
    V, F, _, _ = measure.marching_cubes(d.reshape((resolution,) * 3), level=0.0, spacing=(step,) * 3)
    V = V - 1.0  # skimage winds faces outward (towards increasing SDF), as we want
    return np.asarray(V, dtype=np.float64), np.ascontiguousarray(F, dtype=np.int64)


def _double_torus() -> Shape:
    V, F = double_torus_mesh()
    return Shape("double-torus", V, F)


def shape_mesh_in_original_frame(shape: Shape) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Return the shape's (V, F) mapped back to its original frame."""
    return shape.normalization.to_original(shape.V), shape.F


def load_oriented_mesh(path: str | os.PathLike[str]) -> tuple[NDArray[np.float64], NDArray[np.int64], tuple[str, ...]]:
    """Load a mesh file with its triangles facing outward (see :mod:`genie_inr.shapes.orientation`).

    Returns
    -------
    V : (n, 3) float64 array, as in the file.
    F : (m, 3) int64 array, some rows reversed where the file's faced inward or disagreed.
    repairs : what was fixed, one line each (empty when nothing was); each is also logged as a warning.
    """
    V, F = load_mesh(path)
    fixed = orient_faces(V, F)
    note = fixed.describe(str(path))
    if note:
        log.warning("%s", note)
    return V, fixed.F, (note,) if note else ()


def _bunny_mesh(file_name: str, name: str) -> Shape:
    V, F, repairs = load_oriented_mesh(_data_file(file_name))
    # Both bunny meshes share the scan's bounding box, so the scan's normalization is theirs.
    scan_V, _ = _bunny_scan_vertices()
    norm = Normalization.from_vertices(scan_V)
    return Shape(name, norm.to_normalized(V), F, normalization=norm, repairs=repairs)


@functools.cache
def _bunny_scan_vertices() -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    return load_mesh(_data_file("stanford-bunny.obj"))


_BUILDERS: dict[str, Callable[[], Shape]] = {
    "sphere": _sphere,
    "torus": _torus,
    "cylinder": _cylinder,
    "sheet": _sheet,
    "ellipsoid": _ellipsoid,
    "double-torus": _double_torus,
    "bunny": lambda: _bunny_mesh("stanford-bunny.obj", "bunny"),
    "bunny-closed": lambda: _bunny_mesh("stanford-bunny-closed.ply", "bunny-closed"),
}

#: Names accepted wherever a shape is asked for.
SHAPE_NAMES = tuple(_BUILDERS)


@functools.cache
def _named_shape(name: str) -> Shape:
    return _BUILDERS[name]()


def shape_from_mesh_file(path: str | os.PathLike[str], normalization: Normalization | None = None) -> Shape:
    """Load a mesh file, face it outward and normalize it into [-1, 1]^3 (see :mod:`normalization`).

    With ``normalization`` given, that transform is used instead of the mesh's own, so that
    several meshes (the heads of one model, say) share one frame.
    """
    V, F, repairs = load_oriented_mesh(path)
    norm = normalization or Normalization.from_vertices(V)
    return Shape(str(path), norm.to_normalized(V), F, normalization=norm, repairs=repairs)


def make_shape(name_or_path: str | os.PathLike[str], normalization: Normalization | None = None) -> Shape:
    """Return the named shape, or the shape in the given mesh file.

    Names: ``sphere``, ``torus``, ``cylinder``, ``sheet``, ``ellipsoid``, ``double-torus``,
    ``bunny`` (the open Stanford scan) and ``bunny-closed`` (its hole-filled copy).
    A name that is also an existing file's path is read as the file. ``normalization``
    applies to mesh files only (see :func:`shape_from_mesh_file`); named shapes keep theirs.

    Examples
    --------
    >>> s = make_shape("sphere")
    >>> float(s.signed_distance([[0.0, 0.0, 0.0]])[0])
    -0.9
    """
    key = str(name_or_path)
    p = Path(key)
    if p.exists() or p.suffix.lower() in MESH_SUFFIXES:
        return shape_from_mesh_file(p, normalization)
    if key in _BUILDERS:
        return _named_shape(key)
    raise GenieInputError(f"unknown shape '{key}': not a mesh file, and not one of {', '.join(SHAPE_NAMES)}")
