"""Benchmark: marching cubes of the narrow band's crossing blocks, by method, side by side.

    python bench/marching_cubes_blocks.py [--resolutions 128 256] [--edits 3] [--repeats 5]

On the bundled bunny, a NarrowBandMesher takes ``--edits`` random mode-slider moves (modes 0-9,
amplitudes in the editor's slider range +-0.05, accumulated as in the editor); after each, its
grid values and crossing blocks (``NarrowBandMesher.marching_cubes_input``) are meshed by every
method below, interleaved round by round so that load on the machine hits all alike:

- ``dense + mask``: skimage on the whole R^3 grid with a mask of the crossing blocks' cells
  (``genie_inr.mesh.crossing_blocks_mesh``, what ``NarrowBandMesher.mesh`` runs);
- ``grid, no mask``: skimage on the whole grid, every cell (for scale);
- ``bricks, one call``: the crossing blocks' (b+1)^3 node bricks gathered into a compact array
  (bricks side by side in 3-D, seam cells masked out), one skimage call, then the vertices that
  several bricks share on block faces welded by the grid edge they lie on;
- ``bricks, a call each``: skimage once per brick, the same weld;
- ``bounding box`` / ``slab (axis 0)``: skimage on the crossing blocks' bounding box (a copy),
  or only its range along the first axis (a view, no copy), with the mask;
- ``vtk flying edges`` (grid, bounding box): ``vtkFlyingEdges3D`` (VTK, a dependency of pyvista);
- ``pymcubes``: PyMCubes on the grid, when importable (not a dependency of genie-inr).

VTK and PyMCubes have no mask: they mesh every sign change of the grid. Each mesh is compared
with ``dense + mask``: vertex and face counts, the largest distance from a vertex to the other
mesh's nearest vertex (both ways), whether the faces are the same triangles of vertex positions
(orientation kept), Chamfer and Hausdorff (``genie_inr.metrics.surface_distances``, 100,000
samples, normalized frame), and edges used by one face (boundary) or by more than two.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from collections.abc import Callable

import numpy as np
import skimage
import torch
from numpy.lib.stride_tricks import as_strided
from numpy.typing import NDArray
from scipy.spatial import cKDTree
from skimage import measure

from genie_inr.checkpoint import bundled_checkpoint, load_checkpoint
from genie_inr.edit import EditSession, mode_parameters
from genie_inr.mesh import GRID_LOW, NarrowBandMesher, crossing_blocks_mesh, edge_face_counts, flying_edges_mesh
from genie_inr.mesh.block_marching import crossing_cells_mask
from genie_inr.metrics import surface_distances
from genie_inr.model import head_parameters

Mesh = tuple[NDArray[np.float64], NDArray[np.int64]]
Method = Callable[[NDArray[np.float32], NDArray[np.bool_], int, float], Mesh]


def normalized(G: NDArray[np.float64], h: float) -> NDArray[np.float64]:
    """Grid index coordinates (n, 3) to the normalized frame."""
    return G * h + GRID_LOW


def node_bricks(values: NDArray[np.float32], blocks: NDArray[np.int64], b: int) -> NDArray[np.float32]:
    """Return the (n, b+1, b+1, b+1) node values each block's cells use (clipped at the grid's end)."""
    R = values.shape[0]
    origin = blocks * b
    inside = (origin + b <= R - 1).all(axis=1)
    out = np.empty((len(blocks), b + 1, b + 1, b + 1), dtype=np.float32)
    n_in = (R - 1 - b) // b + 1  # blocks whose brick lies inside the grid, per axis
    s = values.strides
    view = as_strided(values, (n_in, n_in, n_in, b + 1, b + 1, b + 1), (b * s[0], b * s[1], b * s[2], *s))
    i = blocks[inside]
    out[inside] = view[i[:, 0], i[:, 1], i[:, 2]]
    if not inside.all():
        local = np.arange(b + 1)
        o = origin[~inside]
        ii, jj, kk = (np.minimum(o[:, a, None] + local, R - 1) for a in range(3))
        out[~inside] = values[ii[:, :, None, None], jj[:, None, :, None], kk[:, None, None, :]]
    return out


def brick_cell_masks(blocks: NDArray[np.int64], b: int, R: int) -> NDArray[np.bool_]:
    """Return skimage masks (n, b+1, b+1, b+1): the block's own cells that exist (by upper corner)."""
    upper = blocks[:, :, None] * b + np.arange(b + 1)  # (n, 3, b+1) node index along each axis
    ok = (upper <= R - 1) & (np.arange(b + 1) >= 1)
    return ok[:, 0, :, None, None] & ok[:, 1, None, :, None] & ok[:, 2, None, None, :]


def welded(local: NDArray[np.float64], origin: NDArray[np.int64], F: NDArray[np.int64], R: int, h: float) -> Mesh:
    """Merge vertices that lie on the same grid edge; local (n, 3) brick coordinates, origin (n, 3) nodes.

    An edge vertex has two integral coordinates; the third names the edge. A vertex at a node
    (all integral: a zero value at the node, or a ratio of values below float32 resolution) is
    keyed by its node, and a cell-centre vertex (Lewiner's subdivided cases) by itself.
    """
    G = local + origin
    integral = local == np.floor(local)
    k = integral.sum(axis=1)
    axis = np.where(k == 2, np.argmin(integral, axis=1), 3)
    node = np.floor(G).astype(np.int64)
    key = ((node[:, 0] * R + node[:, 1]) * R + node[:, 2]) * 4 + axis
    centre = k < 2
    key[centre] = -1 - np.flatnonzero(centre)
    _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    return normalized(G[first], h), inverse.reshape(-1)[F]


def bricks_one_call(values: NDArray[np.float32], crossing: NDArray[np.bool_], b: int, h: float) -> Mesh:
    R = values.shape[0]
    blocks = np.argwhere(crossing)
    n = len(blocks)
    P = int(np.ceil(n ** (1 / 3)))
    P0 = -(-n // (P * P))
    bricks = np.ones((P0 * P * P, b + 1, b + 1, b + 1), dtype=np.float32)
    bricks[:n] = node_bricks(values, blocks, b)
    masks = np.zeros(bricks.shape, dtype=bool)
    masks[:n] = brick_cell_masks(blocks, b, R)
    shape = (P0 * (b + 1), P * (b + 1), P * (b + 1))
    side_by_side = bricks.reshape(P0, P, P, b + 1, b + 1, b + 1).transpose(0, 3, 1, 4, 2, 5).reshape(shape)
    mask = masks.reshape(P0, P, P, b + 1, b + 1, b + 1).transpose(0, 3, 1, 4, 2, 5).reshape(shape)
    V, F, _, _ = measure.marching_cubes(side_by_side, 0.0, mask=mask)
    slot = np.floor(V / (b + 1)).astype(np.int64)
    brick = (slot[:, 0] * P + slot[:, 1]) * P + slot[:, 2]
    local = V.astype(np.float64) - slot * (b + 1)
    return welded(local, blocks[brick] * b, F.astype(np.int64), R, h)


def bricks_a_call_each(values: NDArray[np.float32], crossing: NDArray[np.bool_], b: int, h: float) -> Mesh:
    R = values.shape[0]
    blocks = np.argwhere(crossing)
    bricks = node_bricks(values, blocks, b)
    masks = brick_cell_masks(blocks, b, R)
    locals_, origins, faces, count = [], [], [], 0
    for i in range(len(blocks)):
        if not (bricks[i].min() <= 0.0 <= bricks[i].max()):
            continue
        try:
            V, F, _, _ = measure.marching_cubes(bricks[i], 0.0, mask=masks[i])
        except RuntimeError:  # no vertex in this brick's cells
            continue
        locals_.append(V.astype(np.float64))
        origins.append(np.broadcast_to(blocks[i] * b, V.shape))
        faces.append(F.astype(np.int64) + count)
        count += len(V)
    return welded(np.concatenate(locals_), np.concatenate(origins), np.concatenate(faces), R, h)


def cropped(values: NDArray[np.float32], crossing: NDArray[np.bool_], b: int, h: float, axes: tuple[int, ...]) -> Mesh:
    """skimage with the mask on the crossing blocks' range along ``axes`` (the others whole)."""
    R = values.shape[0]
    blo, bhi = np.zeros(3, dtype=np.int64), np.array(crossing.shape)
    for a in axes:
        hit = np.flatnonzero(crossing.any(axis=tuple(c for c in range(3) if c != a)))
        blo[a], bhi[a] = hit[0], hit[-1] + 1
    lo, hi = blo * b, np.minimum(bhi * b, R - 1)
    sub = np.ascontiguousarray(values[lo[0] : hi[0] + 1, lo[1] : hi[1] + 1, lo[2] : hi[2] + 1])
    c = crossing[blo[0] : bhi[0], blo[1] : bhi[1], blo[2] : bhi[2]]
    V, F, _, _ = measure.marching_cubes(sub, 0.0, mask=crossing_cells_mask(c, b, sub.shape))
    return normalized(V.astype(np.float64) + lo, h), F.astype(np.int64)


def grid_unmasked(values: NDArray[np.float32], crossing: NDArray[np.bool_], b: int, h: float) -> Mesh:
    V, F, _, _ = measure.marching_cubes(values, 0.0)
    return normalized(V.astype(np.float64), h), F.astype(np.int64)


def vtk_flying_edges(values: NDArray[np.float32], lo: NDArray[np.int64], h: float) -> Mesh:
    """VTK's flying edges of a (cropped) grid whose first node is node ``lo`` of the full grid."""
    V, F = flying_edges_mesh(values, h)
    return V + lo * h, F


def vtk_grid(values: NDArray[np.float32], crossing: NDArray[np.bool_], b: int, h: float) -> Mesh:
    return vtk_flying_edges(values, np.zeros(3, dtype=np.int64), h)


def vtk_box(values: NDArray[np.float32], crossing: NDArray[np.bool_], b: int, h: float) -> Mesh:
    R = values.shape[0]
    hit = np.argwhere(crossing)
    lo, hi = hit.min(axis=0) * b, np.minimum(hit.max(axis=0) * b + b, R - 1)
    sub = np.ascontiguousarray(values[lo[0] : hi[0] + 1, lo[1] : hi[1] + 1, lo[2] : hi[2] + 1])
    return vtk_flying_edges(sub, lo, h)


def pymcubes_grid(values: NDArray[np.float32], crossing: NDArray[np.bool_], b: int, h: float) -> Mesh:
    import mcubes

    V, F = mcubes.marching_cubes(values, 0.0)
    return normalized(np.asarray(V, dtype=np.float64), h), np.asarray(F, dtype=np.int64)


def methods() -> dict[str, Method]:
    found: dict[str, Method] = {
        "dense + mask (skimage, today)": crossing_blocks_mesh,
        "grid, no mask (skimage)": grid_unmasked,
        "bricks, one call (skimage)": bricks_one_call,
        "bricks, a call each (skimage)": bricks_a_call_each,
        "bounding box (skimage)": lambda v, c, b, h: cropped(v, c, b, h, (0, 1, 2)),
        "slab along axis 0 (skimage)": lambda v, c, b, h: cropped(v, c, b, h, (0,)),
    }
    try:
        import vtk  # noqa: F401

        found["vtk flying edges, grid"] = vtk_grid
        found["vtk flying edges, bounding box"] = vtk_box
    except ImportError:
        print("vtk not importable: its rows are left out")
    try:
        import mcubes  # noqa: F401

        found["pymcubes, grid"] = pymcubes_grid
    except ImportError:
        print("PyMCubes not importable (pip install pymcubes): its row is left out")
    return found


def oriented_triangles(F: NDArray[np.int64]) -> NDArray[np.int64]:
    """Faces rotated to start at their smallest index (orientation kept), sorted: comparable as sets."""
    r = np.argmin(F, axis=1)
    rows = np.arange(len(F))
    G = np.stack([F[rows, (r + i) % 3] for i in range(3)], axis=1)
    return G[np.lexsort(G.T[::-1])]


def compare(V: NDArray[np.float64], F: NDArray[np.int64], Vr: NDArray[np.float64], Fr: NDArray[np.int64]) -> dict:
    """Compare mesh (V, F) with the reference (Vr, Fr); see the module docstring for the measures.

    Faces are compared as triangles of positions: the reference's coincident vertices (skimage keeps one
    vertex per grid edge, so a surface through a node leaves several at one point) form one position.
    """
    positions, group = np.unique(Vr, axis=0, return_inverse=True)
    to_ref, match = cKDTree(positions).query(V)
    from_ref, _ = cKDTree(V).query(Vr)
    offset = float(max(to_ref.max(), from_ref.max()))
    same_faces = (
        offset < 1e-6
        and len(F) == len(Fr)
        and np.array_equal(oriented_triangles(match[F]), oriented_triangles(group.reshape(-1)[Fr]))
    )
    d = surface_distances(V, F, Vr, Fr, n=100_000, seed=0)
    uses = edge_face_counts(F)
    return {
        "counts": len(V) == len(Vr) and len(F) == len(Fr),
        "vertex offset": offset,
        "same faces": bool(same_faces),
        "CD": d.chamfer,
        "HD": d.hausdorff,
        "boundary": int((uses == 1).sum()),
        "over2": int((uses > 2).sum()),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--resolutions", type=int, nargs="+", default=[128, 256])
    parser.add_argument("--edits", type=int, default=3, help="mode-slider moves; each state is meshed and checked")
    parser.add_argument("--repeats", type=int, default=5, help="timed rounds per state (all methods each round)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    try:
        import vtk

        vtk_version = vtk.vtkVersion.GetVTKVersion()
    except ImportError:
        vtk_version = "missing"
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at start; "
        f"skimage {skimage.__version__}, vtk {vtk_version}, numpy {np.__version__}, "
        f"torch {torch.__version__} ({torch.get_num_threads()} threads)"
    )
    model = load_checkpoint(bundled_checkpoint("bunny")).model
    session = EditSession(model, np.random.default_rng(args.seed).uniform(-1, 1, size=(20_000, 3)))
    directions = np.stack([mode_parameters(session.modes, {k: 1.0}) for k in range(10)])
    theta = head_parameters(model, 0)
    found = methods()
    for R in args.resolutions:
        mesher = NarrowBandMesher(model, R)
        h = mesher.step
        rng = np.random.default_rng(args.seed + 1)
        coefficients = np.zeros(len(directions))
        seconds: dict[str, list[float]] = {name: [] for name in found}
        checks: dict[str, list[dict]] = {name: [] for name in found}
        crossing_counts, sizes, loop_seconds = [], [], []
        for _ in range(args.edits):
            coefficients[rng.integers(len(directions))] = rng.uniform(-0.05, 0.05)
            values, crossing = mesher.marching_cubes_input(theta + coefficients @ directions)
            values = values.copy()
            crossing_counts.append(int(crossing.sum()))
            meshes = {}
            nothing = np.zeros(values.shape, dtype=bool)
            for _ in range(args.repeats):
                for name, method in found.items():
                    t = time.perf_counter()
                    meshes[name] = method(values, crossing, mesher.block, h)
                    seconds[name].append(time.perf_counter() - t)
                t = time.perf_counter()
                try:  # skimage's walk over every cell of the grid, with no cell to mesh
                    measure.marching_cubes(values, 0.0, mask=nothing)
                except RuntimeError:
                    pass
                loop_seconds.append(time.perf_counter() - t)
            reference = meshes["dense + mask (skimage, today)"]
            sizes.append(f"{len(reference[0])} V / {len(reference[1])} F")
            for name in found:
                checks[name].append(compare(*meshes[name], *reference))
        base = statistics.median(seconds["dense + mask (skimage, today)"])
        print(
            f"\n{R}^3, block {mesher.block}: {args.edits} slider states, crossing blocks "
            f"{min(crossing_counts)}-{max(crossing_counts)} of {mesher.num_blocks**3}, "
            f"{args.repeats} rounds each; today's meshes {', '.join(sizes)}; "
            f"load average {os.getloadavg()[0]:.1f} now\n"
        )
        print(
            f"skimage's walk over the grid's cells with an empty mask: {1000 * statistics.median(loop_seconds):.1f} ms "
            f"(median), the most that skipping the cells outside the crossing blocks can save\n"
        )
        print(
            "| method | median | today / method | V, F counts as today | vertex offset (max) | same faces | CD (max) "
            "| Hausdorff (max) | boundary edges | edges in > 2 faces |"
        )
        print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
        for name in found:
            med = statistics.median(seconds[name])
            c = checks[name]
            print(
                f"| {name} | {1000 * med:.1f} ms | {base / med:.2f}x | {sum(x['counts'] for x in c)} of {len(c)} | "
                f"{max(x['vertex offset'] for x in c):.1e} | "
                f"{sum(x['same faces'] for x in c)} of {len(c)} | {max(x['CD'] for x in c):.1e} | "
                f"{max(x['HD'] for x in c):.1e} | {max(x['boundary'] for x in c)} | {max(x['over2'] for x in c)} |"
            )


if __name__ == "__main__":
    main()
