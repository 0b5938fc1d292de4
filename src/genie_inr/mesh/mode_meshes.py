"""A head's surface displaced along its deformation modes, each at the largest amplitude that keeps it whole.

A mode k adds alpha Delta f_k to the head; on the zero level set |grad f| ~ 1, so the surface moves along its normal
by about -alpha Delta f_k(x). The amplitude is that normal displacement's rms over the head's own surface, in SDF
units. When the displaced surface breaks into more connected pieces than the original (the linearization no
longer holds), the amplitude is halved. ``genie-inr modes --render``, the demo's mode picture and the mode gallery
of ``genie-inr study modes`` all draw modes this way.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from genie_inr.gram import feature_matrix
from genie_inr.mesh.defaults import MODE_AMPLITUDE
from genie_inr.mesh.grid_features import GridFeatures
from genie_inr.mesh.pieces import MeshArrays, connected_pieces, largest_clean_step
from genie_inr.model import EditableModel, head_parameters
from genie_inr.modes import DeformationModes, check_mode_index
from genie_inr.sampling import surface_points_with_normals


@dataclass(frozen=True)
class DisplacedMode:
    """One mode drawn on a surface: the amplitude asked for and the one used."""

    mode: int
    eigenvalue: float
    requested_amplitude: float
    amplitude: float
    """rms normal displacement actually used (SDF units)."""
    alpha: float
    """The coefficient on the unit eigenvector v_k."""
    clean: bool
    """Whether the displaced surface has no more connected pieces than the original."""


def clean_mode_meshes(
    model: EditableModel,
    modes: DeformationModes,
    indices: list[int],
    grid: GridFeatures,
    head: int = 0,
    amplitude: float = MODE_AMPLITUDE,
    seed: int = 0,
) -> tuple[MeshArrays, list[DisplacedMode], list[MeshArrays]]:
    """Return the head's mesh, and for each mode its entry and the mesh displaced by the largest clean amplitude.

    Each mode is scaled to an rms normal displacement of ``amplitude`` on the head's surface (20,000 points),
    halved (:func:`genie_inr.mesh.pieces.largest_clean_step`) while the displaced surface has more connected
    pieces than the original. ``grid`` must hold the features with the bias column exactly when ``modes`` does.
    """
    for k in indices:
        check_mode_index(k, modes.dim)
    theta = head_parameters(model, head, modes.bias)
    V0, F0 = grid.mesh(theta)
    base_pieces = connected_pieces(V0, F0)
    P, _ = surface_points_with_normals(V0, F0, 20_000, seed)
    H_surface = feature_matrix(model, P, modes.bias)
    entries, meshes = [], []
    for k in indices:
        v = modes.vectors[:, k]
        rms_surface = float(np.sqrt(np.mean((H_surface @ v) ** 2)))
        step = largest_clean_step(grid.mesh, theta, v, rms_surface, amplitude, base_pieces)
        entries.append(DisplacedMode(k, float(modes.eigenvalues[k]), amplitude, step.amplitude, step.alpha, step.clean))
        meshes.append((step.V, step.F))
    return (V0, F0), entries, meshes


def displaced_mode_title(entry: DisplacedMode) -> str:
    """Return a picture panel's title: the mode and the rms displacement used."""
    return f"mode {entry.mode}, rms {entry.amplitude:g}" + ("" if entry.clean else " (not clean)")
