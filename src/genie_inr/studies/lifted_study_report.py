"""The lifted-edit study's report: one table for the ear drags, one for the squeeze (Markdown)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from genie_inr.errors import GenieInputError
from genie_inr.studies.lifted_study import EDITS, LiftedStudyResult, LiftedStudyRow
from genie_inr.studies.report_files import markdown_table

DRAG_HEADER = (
    "method",
    "edit",
    "unknowns",
    "handle miss",
    "far mean",
    "far max",
    "ball fidelity",
    "volume change",
    "eta",
    "held-out rmse",
    "roughness",
    "form s",
    "factor s",
    "solve s",
)
SQUEEZE_HEADER = (
    "method",
    "unknowns",
    "eta",
    "CD",
    "HD",
    "pieces",
    "volume change",
    "held-out rmse",
    "roughness",
    "form s",
    "factor s",
    "solve s",
)


def _value(v: float | int | None) -> float | int | str:
    return "n/a" if v is None else v


def lifted_study_markdown(result: LiftedStudyResult) -> str:
    """Return the study's two tables, with what every column measures in one line each.

    Examples
    --------
    >>> from genie_inr.studies.scales import LIFTED_SCALES
    >>> row = LiftedStudyRow("plain", "squeeze", 129, eta=0.5, chamfer=0.03, hausdorff=0.1, pieces=1)
    >>> print(lifted_study_markdown(LiftedStudyResult(LIFTED_SCALES["test"], [row])).splitlines()[-1])
    | plain | 129 | 0.5 | 0.03 | 0.1 | 1 | n/a | n/a | n/a | 0 | 0 | 0 |
    """
    drags = [r for r in result.rows if r.edit in EDITS[:2]]
    squeezes = [r for r in result.rows if r.edit == EDITS[2]]

    def drag_cells(r: LiftedStudyRow) -> list[object]:
        return [
            r.method,
            r.edit,
            r.unknowns,
            *map(_value, (r.handle_miss, r.far_mean_motion, r.far_max_motion, r.ball_fidelity)),
            *map(_value, (r.volume_change_relative, r.eta, r.held_out_rmse, r.roughness)),
            r.seconds_form,
            r.seconds_factorization,
            r.seconds_solve,
        ]

    def squeeze_cells(r: LiftedStudyRow) -> list[object]:
        return [
            r.method,
            r.unknowns,
            *map(_value, (r.eta, r.chamfer, r.hausdorff, r.pieces, r.volume_change_relative)),
            *map(_value, (r.held_out_rmse, r.roughness)),
            r.seconds_form,
            r.seconds_factorization,
            r.seconds_solve,
        ]

    s = result.scale
    return "\n".join(
        [
            f"Ear drag: the topmost vertex by {s.move:g} along +x, radius {s.radius:g}, keep region beyond "
            f"{s.keep_beyond:g}; distances on {s.resolution}^3 meshes, volume change relative; the drag target's own "
            f"roughness is {result.drag_target_roughness:.4g}.",
            "",
            markdown_table(DRAG_HEADER, [drag_cells(r) for r in drags]),
            "",
            f"Squeeze to {s.squeeze:.0%} height; CD and HD to the squeezed reference mesh ({s.metric_samples} points "
            "per surface).",
            "",
            markdown_table(SQUEEZE_HEADER, [squeeze_cells(r) for r in squeezes]),
        ]
    )


#: The colour scale of the motion maps: log10 of the distance, from 1e-6 (or less) to 1e-1 (or more).
MOTION_LOG_RANGE = (-6.0, -1.0)


def plot_lifted_motion(result: LiftedStudyResult, path: str | os.PathLike[str], edit: str = EDITS[0]) -> Path:
    """Draw the base mesh once per method, coloured by log10 of how far each vertex moved in ``edit``: a PNG.

    Raises GenieInputError when the result holds no motion of that edit (a result read back from JSON).
    """
    from genie_inr.render import render_meshes

    names = [name for name in result.motions if name.endswith(f", {edit}")]
    if result.base_mesh is None or not names:
        raise GenieInputError(f"the study result holds no motion maps of '{edit}'")
    low, high = MOTION_LOG_RANGE
    values = [np.log10(np.maximum(result.motions[name], 10.0**low)) for name in names]
    titles = [f"{name.rsplit(', ', 1)[0]}: log10 motion" for name in names]
    mesh = result.base_mesh
    return render_meshes(
        [mesh] * len(names), path, titles=titles, panel_size=360, vertex_values=values, value_range=(low, high)
    )
