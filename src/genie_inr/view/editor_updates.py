"""What the editor's moves return: the new mesh, a stroke's edit, a target proposal, the stored band."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from genie_inr.edit import ConstrainedEditResult, EditDiagnostics
from genie_inr.mesh import LiftedBandMesher, NarrowBandMesher, band_mesher, crossing_blocks_mesh
from genie_inr.metrics import surface_distances
from genie_inr.model import LastLayerModel


@dataclass(frozen=True)
class BandReport:
    """What the editor stored of the reachable band, and what that means for later moves."""

    blocks: int
    """Blocks the sliders and the blend can reach (0 when nothing is stored)."""
    grid_blocks: int
    """Blocks of the whole grid."""
    kind: str
    """"full" (every theta served), "projected" (theta in the slider span only) or "none"."""
    nbytes: int
    """Bytes of the stored band features."""
    seconds: float
    """Time to find and store the band (network evaluation included)."""
    mode_range: float
    """Slider half-width the band covers (smaller than asked when the budget forced it)."""
    note: str
    """One line for the log and the status panel."""


@dataclass(frozen=True)
class MeshUpdate:
    """A new mesh (normalized frame) and what it cost."""

    V: NDArray[np.float64]
    """Vertices (n, 3)."""
    F: NDArray[np.int64]
    """Faces (m, 3)."""
    seconds: float
    """From the parameter change to the mesh: theta, band mat-vec and marching cubes."""
    seconds_network: float
    """Part of ``seconds`` spent evaluating features of blocks not yet cached (0 once warm)."""


def lewiner_mesh(
    mesher: NarrowBandMesher | LiftedBandMesher, model: LastLayerModel, theta: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Return the mesh of theta by Lewiner's marching cubes (as ``genie-inr mesh``), whatever ``mesher`` shows."""
    if isinstance(mesher, NarrowBandMesher):
        values, crossing = mesher.marching_cubes_input(theta)
        return crossing_blocks_mesh(values, crossing, mesher.block, mesher.step, "lewiner")
    return band_mesher(model, mesher.resolution, memory_budget=mesher.memory_budget).mesh(theta)


def mesh_chamfer(base: tuple[NDArray[np.float64], NDArray[np.int64]], update: MeshUpdate, n: int = 2000) -> float:
    """Return the Chamfer distance between a mesh (V, F) and an update's mesh, ``n`` samples each (seed 0)."""
    return float(surface_distances(base[0], base[1], update.V, update.F, n=n, seed=0).chamfer)


@dataclass(frozen=True)
class TargetProposal:
    """A one-shot edit toward a target mesh, computed but not applied yet."""

    name: str
    """Where the target came from."""
    delta: NDArray[np.float64]
    """The update of the edited head's parameters (D,)."""
    diagnostics: EditDiagnostics
    """eta, the relative residual, timings."""


@dataclass(frozen=True)
class StrokeUpdate:
    """One handle move of a drag or brush: the new mesh and the closed-form edit behind it."""

    mesh: MeshUpdate
    result: ConstrainedEditResult
    """eta, residual and the locality numbers (handle miss, far-surface motion, volume) of the edit."""
    seconds_solve: float
    """Target, constrained solve and diagnostics of this move (the mesh's time is in ``mesh.seconds``)."""

    @property
    def handle_miss(self) -> float | None:
        """|f'(q)| at the handle (drags), None for brushes."""
        miss = self.result.locality.handle_miss
        return float(max(miss)) if miss else None
