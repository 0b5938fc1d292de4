"""Marching cubes of a grid's cells restricted to a set of blocks: the narrow band's last step.

:class:`~genie_inr.mesh.NarrowBandMesher` knows which blocks of ``block^3`` cells can hold a
sign change (the *crossing* blocks); every other cell of its grid holds a constant or values of
one sign. :func:`crossing_blocks_mesh` runs skimage's marching cubes (Lewiner) on the grid with
a mask of the crossing blocks' cells, so cells elsewhere produce no triangle.

Why a mask over the whole grid, not a compact volume of only the crossing blocks:
``bench/marching_cubes_blocks.py`` compares (docs/benchmarks.md, section "Marching cubes of the
narrow band's blocks"), on the bundled bunny after mode-slider edits at 128^3 and 256^3, (a) this
masked dense call, (b) one call over the crossing blocks' node bricks stacked into a compact array
(seam cells masked, duplicate block-face vertices welded), (c) sub-box crops, and (d) VTK's flying
edges and PyMCubes. skimage's cost is dominated by the cells that hold triangles, which every exact
variant visits alike; the masked loop over the empty rest of the grid is the smaller part, and the
compact variants spend it again on gathering, extra seam vertices and the weld. Welding is not even
safe by position: where the surface passes through a node (within float32 rounding) skimage leaves
one vertex per grid edge at that point, which a weld by position merges.

VTK's flying edges (``method="flying-edges"``, :func:`flying_edges_mesh`) walks the whole grid
without a mask and is still several times faster than skimage (one thread each; the table is in
docs/benchmarks.md). It gives the same vertices (the same linear interpolation on the same grid
edges, to float32 rounding) but triangulates some ambiguous cells (a face with two diagonal
corners of each sign) differently from Lewiner's tables, so its mesh is a valid, watertight
marching-cubes mesh of the same field that is not bit for bit ``extract_mesh``'s. The editor
draws with it; ``lewiner`` stays the default everywhere else. Cells outside the crossing blocks
hold no sign change (the mesher's repair pass guarantees it), so no mask is needed. Flying edges
runs on torch's thread count (:func:`use_vtk_threads`); its mesh is the same on any count.
"""

from __future__ import annotations

import functools

import numpy as np
import torch
from numpy.typing import NDArray
from skimage import measure

from genie_inr.errors import GenieInputError
from genie_inr.mesh.block_classification import ComputedBlocks, shifted_slices
from genie_inr.mesh.defaults import MARCHING_CUBES_METHODS
from genie_inr.mesh.extraction import GRID_LOW


def crossing_blocks(computed: ComputedBlocks) -> NDArray[np.bool_]:
    """Return blocks (nb, nb, nb) whose cells can hold a sign change, for marching cubes' mask.

    Block k's cells use the nodes owned by k and by its upper neighbours k + e, e in {0, 1}^3,
    so it is needed only if the value range over those 8 blocks straddles zero.

    Examples
    --------
    >>> from genie_inr.mesh.block_classification import ComputedBlocks
    >>> computed = ComputedBlocks(2, 1)
    >>> computed.mask[:] = True  # every block holds true values: -1 at block 0, +1 elsewhere
    >>> computed.add(np.arange(8), np.array([[-1.0]] + [[1.0]] * 7, dtype=np.float32))
    >>> int(crossing_blocks(computed).sum()), bool(crossing_blocks(computed)[0, 0, 0])
    (1, True)
    """
    le8, ge8 = computed.nonpositive.copy(), computed.nonnegative.copy()
    for axis in range(3):  # over k + {0, 1}^3, one axis at a time
        upper, lower = shifted_slices(axis)
        le8[lower] |= le8[upper]
        ge8[lower] |= ge8[upper]
    return computed.mask & le8 & ge8


def crossing_cells_mask(crossing: NDArray[np.bool_], block: int, shape: tuple[int, ...]) -> NDArray[np.bool_]:
    """Return skimage's marching-cubes mask (``shape``, nodes per axis) of the crossing blocks' cells.

    Block (i, j, k) owns the cells whose lower corner is a node in [b i, b i + b) x ... (b =
    ``block``); skimage reads ``mask[i, j, k]`` for the cell whose *upper* corner is node (i, j, k),
    hence the shift by one node. Cells past the last node (block size not dividing the cells per
    axis) do not exist and are dropped.
    """
    b = block
    n0, n1, n2 = shape
    cells = np.repeat(np.repeat(np.repeat(crossing, b, 0), b, 1), b, 2)
    mask = np.zeros(shape, dtype=bool)
    mask[1:, 1:, 1:] = cells[: n0 - 1, : n1 - 1, : n2 - 1]
    return mask


def crossing_blocks_mesh(
    values: NDArray[np.float32], crossing: NDArray[np.bool_], block: int, step: float, method: str = "lewiner"
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Return (V (n, 3) float64, F (m, 3) int64) of the zero level set in the crossing blocks' cells.

    Parameters
    ----------
    values : (R, R, R) float32 array
        Grid values on [-1, 1]^3 (node (i, j, k) at -1 + step (i, j, k)); only the nodes of the
        crossing blocks' cells are read for triangles.
    crossing : (nb, nb, nb) bool array
        Blocks whose cells are meshed, nb = ceil(R / block).
    block : int
        Cells per block edge.
    step : float
        Grid spacing, 2 / (R - 1).
    method : str
        ``"lewiner"`` (skimage with the crossing blocks' mask) or ``"flying-edges"`` (VTK on the
        whole grid, which must then hold no sign change outside the crossing blocks' cells).

    Returns
    -------
    V, F
        Vertices in the normalized frame and faces wound so that normals point towards increasing
        values, as :func:`~genie_inr.mesh.marching_cubes_mesh`; both empty when no crossing cell
        holds a sign change.

    Examples
    --------
    With every block crossing, the mesh is the dense one:

    >>> from genie_inr.mesh import grid_points, marching_cubes_mesh
    >>> R = 20
    >>> f = (np.linalg.norm(grid_points(R), axis=1) - 0.6).reshape(R, R, R).astype(np.float32)
    >>> V, F = crossing_blocks_mesh(f, np.ones((5, 5, 5), dtype=bool), 4, 2 / (R - 1))
    >>> Vd, Fd = marching_cubes_mesh(f.astype(np.float64))
    >>> bool(np.array_equal(F, Fd) and np.abs(V - Vd).max() < 1e-12)
    True
    """
    R = values.shape[0]
    nb = -(-R // block)
    if values.shape != (R, R, R) or crossing.shape != (nb, nb, nb):
        raise GenieInputError(
            f"marching cubes needs values (R, R, R) and crossing blocks (ceil(R / {block}),) * 3, "
            f"got {values.shape} and {crossing.shape}"
        )
    check_marching_cubes_method(method)
    empty = (np.empty((0, 3), dtype=np.float64), np.empty((0, 3), dtype=np.int64))
    if not crossing.any():
        return empty
    if method == "flying-edges":
        return flying_edges_mesh(values, step)
    mask = crossing_cells_mask(crossing, block, values.shape)
    try:
        V, F, _, _ = measure.marching_cubes(values, level=0.0, spacing=(step, step, step), mask=mask)
    except (RuntimeError, ValueError):  # no vertex in the masked cells, or no zero within the values' range
        return empty
    return np.asarray(V + GRID_LOW, dtype=np.float64), np.ascontiguousarray(F, dtype=np.int64)


def check_marching_cubes_method(method: str) -> None:
    """Raise GenieInputError unless ``method`` is one of :data:`MARCHING_CUBES_METHODS`."""
    if method not in MARCHING_CUBES_METHODS:
        raise GenieInputError(f"unknown marching-cubes method '{method}': use {' or '.join(MARCHING_CUBES_METHODS)}")


@functools.lru_cache(maxsize=1)  # set again only when the count changes
def use_vtk_threads(threads: int) -> None:
    """Run VTK's parallel loops (flying edges) on ``threads`` threads, through its STDThread backend.

    :func:`flying_edges_mesh` passes torch's thread count, so VTK follows the process's thread
    policy (:mod:`genie_inr.threads`). Its output does not depend on the count: flying edges
    counts each row's triangles first and writes them in row order.
    """
    from vtkmodules.vtkCommonCore import vtkSMPTools

    if threads > 1:
        vtkSMPTools.SetBackend("STDThread")  # stays Sequential where the build lacks it
    vtkSMPTools.Initialize(max(1, threads))


def flying_edges_mesh(values: NDArray[np.float32], step: float) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Return (V (n, 3) float64, F (m, 3) int64) of the zero level set of grid values by VTK's flying edges.

    ``values`` (R, R, R) on [-1, 1]^3 with spacing ``step``, as :func:`crossing_blocks_mesh`; the
    faces are wound the same way (normals towards increasing values). VTK reads the C-ordered array
    with its x fastest, that is our third axis, so the vertices' axes are reversed on the way out.

    Examples
    --------
    >>> from genie_inr.mesh import grid_points, marching_cubes_mesh
    >>> R = 24
    >>> f = (np.linalg.norm(grid_points(R), axis=1) - 0.6).reshape(R, R, R).astype(np.float32)
    >>> V, F = flying_edges_mesh(f, 2 / (R - 1))
    >>> Vd, Fd = marching_cubes_mesh(f.astype(np.float64))
    >>> from scipy.spatial import cKDTree
    >>> len(V) == len(Vd) and len(F) == len(Fd) and bool(cKDTree(Vd).query(V)[0].max() < 1e-6)
    True
    """
    from vtkmodules.util import numpy_support
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkFiltersCore import vtkFlyingEdges3D

    use_vtk_threads(torch.get_num_threads())
    volume = np.ascontiguousarray(values, dtype=np.float32)
    n0, n1, n2 = volume.shape
    image = vtkImageData()
    image.SetDimensions(n2, n1, n0)
    image.SetSpacing(step, step, step)
    image.SetOrigin(GRID_LOW, GRID_LOW, GRID_LOW)
    image.GetPointData().SetScalars(numpy_support.numpy_to_vtk(volume.reshape(-1), deep=False))
    contour = vtkFlyingEdges3D()
    contour.SetInputData(image)
    contour.SetValue(0, 0.0)
    contour.ComputeNormalsOff()
    contour.ComputeGradientsOff()
    contour.ComputeScalarsOff()
    contour.Update()
    surface = contour.GetOutput()
    if surface.GetNumberOfPoints() == 0:
        return np.empty((0, 3), dtype=np.float64), np.empty((0, 3), dtype=np.int64)
    points = numpy_support.vtk_to_numpy(surface.GetPoints().GetData())
    V = np.ascontiguousarray(points[:, ::-1], dtype=np.float64)
    F = numpy_support.vtk_to_numpy(surface.GetPolys().GetConnectivityArray()).reshape(-1, 3)
    return V, np.ascontiguousarray(F, dtype=np.int64)
