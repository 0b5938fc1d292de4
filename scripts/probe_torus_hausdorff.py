"""Where do the torus edits of the enrichment study reach their Hausdorff maximum? (docs/enrichment.md)

    python scripts/probe_torus_hausdorff.py        # about 4 minutes on 2 cores

Refits the study's single- and multi-head torus models (scale ``quick``, formerly ``cpu``, seed 0; the same fits as
``genie-inr study enrichment --shapes torus``), makes the same one-shot edits toward the four
targets, and for each edit prints the point-to-surface Hausdorff distance, where its maximum lies
(on the target or on the edit), the number of connected components of the edit, and the largest
target-to-edit distance split by target points inside and outside the meshing box [-1, 1]^3.
"""

from __future__ import annotations

from dataclasses import replace

import igl
import numpy as np
import trimesh

from genie_inr.edit import EditSession
from genie_inr.families import deformed_shape, family_training_shapes
from genie_inr.mesh import GRID_HIGH, grid_features
from genie_inr.metrics import surface_distances
from genie_inr.model import head_parameters
from genie_inr.sampling import EDIT_SAMPLING, parse_distribution, sample_points
from genie_inr.studies.enrichment import ENRICHMENT_SCALES, target_combinations
from genie_inr.training import fit_sdf


def _distances(P: np.ndarray, V: np.ndarray, F: np.ndarray) -> np.ndarray:
    squared, _, _ = igl.point_mesh_squared_distance(P, V, F.astype(np.int64))
    return np.sqrt(squared)


def main() -> None:
    scale = ENRICHMENT_SCALES["quick"]
    training = family_training_shapes("torus", scale.num_heads)
    config = replace(scale.fit, seed=0)
    models = {
        "single": fit_sdf(training[:1], config, progress=False).model,
        "multi": fit_sdf(training, config, progress=False).model,
    }
    X = sample_points(training[0], parse_distribution(EDIT_SAMPLING), scale.edit_samples, 0)
    trained, untrained = target_combinations("torus")
    for kind, model in models.items():
        grid = grid_features(model, scale.resolution)
        session = EditSession(model, X)
        for index, combination in enumerate([*trained, untrained], start=1):
            target = deformed_shape("torus", combination)
            edit = session.solve(target.signed_distance(X) - session.head_output(0), 0)
            V, F = grid.mesh(head_parameters(model, 0) + edit.delta)
            d = surface_distances(target.V, target.F, V, F, n=scale.metric_samples)
            PT, _ = trimesh.sample.sample_surface(trimesh.Trimesh(target.V, target.F), 50_000, seed=0)
            PE, _ = trimesh.sample.sample_surface(trimesh.Trimesh(V, F), 50_000, seed=0)
            to_edit, to_target = _distances(PT, V, F), _distances(PE, target.V, target.F)
            outside = np.abs(PT).max(axis=1) > GRID_HIGH
            parts = len(trimesh.Trimesh(V, F).split(only_watertight=False))
            j, k = int(np.argmax(to_edit)), int(np.argmax(to_target))
            print(
                f"{kind} target {index}: HD {d.hausdorff:.3f}, CD {d.chamfer:.4f}; "
                f"max target->edit {to_edit[j]:.3f} at {np.round(PT[j], 3)}, "
                f"max edit->target {to_target[k]:.3f} at {np.round(PE[k], 3)}; {parts} component(s); "
                f"target points outside the box {outside.mean():.1%}, max target->edit inside the box "
                f"{to_edit[~outside].max():.3f}" + (f", outside {to_edit[outside].max():.3f}" if outside.any() else ""),
                flush=True,
            )


if __name__ == "__main__":
    main()
