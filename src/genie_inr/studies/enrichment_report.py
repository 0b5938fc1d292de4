"""report.md of the enrichment study: Table 2 (ours beside the paper's) and the three eta readings."""

from __future__ import annotations

import numpy as np

from genie_inr.families import DEFAULT_FAMILY_AMPLITUDE
from genie_inr.sampling import EDIT_SAMPLING
from genie_inr.studies.enrichment import EnrichmentScale, ShapeResult
from genie_inr.studies.report_files import markdown_table

#: The paper's Table 2: eta_s, d_H^s, eta_m, d_H^m, averaged over three target edits per shape.
PAPER_TABLE2 = {
    "ellipsoid": (0.99779, 7.53e-2, 0.99998, 2.89e-2),
    "cylinder": (0.98375, 1.27e-1, 0.99988, 4.64e-2),
    "sheet": (0.98232, 1.51e-1, 0.99988, 5.15e-2),
    "sphere": (0.99543, 6.35e-2, 0.99996, 2.62e-2),
    "torus": (0.99542, 1.52e-1, 0.99952, 9.51e-2),
}


def enrichment_settings(scale_name: str, scale: EnrichmentScale, seed: int) -> str:
    """Return the settings sentence of report.md for a run at ``scale`` (named ``scale_name``) with ``seed``."""
    c = scale.fit
    return (
        f"scale `{scale_name}`: {c.steps} Adam steps, batch {c.batch_size}, {c.num_points:,} training points"
        f" ({c.sampling}), {scale.num_heads} heads (base + {scale.num_heads - 1} trained modes at amplitude"
        f" {DEFAULT_FAMILY_AMPLITUDE:g}), seed {seed}; edits on N = {scale.edit_samples:,} samples of {EDIT_SAMPLING}"
        f" around the base, meshes at {scale.resolution}³, distances on {scale.metric_samples:,} points per mesh."
    )


def _mean(rows, attr: str, kind: str = "trained") -> float:
    return float(np.mean([getattr(r, attr) for r in rows if r.kind == kind]))


def _etas(rows, kind: str = "trained", full: bool = True) -> str:
    parts = [f"{_mean(rows, 'eta_full', kind):.5f}"] if full else []
    parts += [f"{_mean(rows, 'eta_deformation', kind):.3f}", f"{_mean(rows, 'eta_residual', kind):.3f}"]
    return " / ".join(parts)


def _hd_chain(r: ShapeResult, kind: str) -> str:
    unedited = r.base_to_target_hausdorff[:3] if kind == "trained" else r.base_to_target_hausdorff[3:]
    return (
        f"{np.mean(unedited):.3f} → {_mean(r.single, 'hausdorff', kind):.3f} → {_mean(r.multi, 'hausdorff', kind):.3f}"
    )


def enrichment_verdict(r: ShapeResult) -> bool:
    """True when the multi-head model has a higher eta_full and a lower d_H than the single-head one."""
    return _mean(r.multi, "eta_full") > _mean(r.single, "eta_full") and _mean(r.multi, "hausdorff") < _mean(
        r.single, "hausdorff"
    )


def enrichment_markdown(results: list[ShapeResult], settings: str) -> str:
    """Return report.md for the study."""
    table2, readings, untrained, tradeoff, pictures = [], [], [], [], []
    for r in results:
        p = PAPER_TABLE2.get(r.shape, (np.nan,) * 4)
        table2.append(
            [
                r.shape,
                _mean(r.single, "eta_full"),
                _mean(r.single, "hausdorff"),
                _mean(r.multi, "eta_full"),
                _mean(r.multi, "hausdorff"),
                "yes" if enrichment_verdict(r) else "**no**",
                *(f"{v:g}" for v in p),
            ]
        )
        readings.append([r.shape, _etas(r.single), _etas(r.multi), _hd_chain(r, "trained")])
        untrained.append(
            [
                r.shape,
                r.single[-1].target,
                _etas(r.single, "untrained", full=False),
                _etas(r.multi, "untrained", full=False),
                _hd_chain(r, "untrained"),
            ]
        )
        tradeoff.append(
            [r.shape, r.single_fit_chamfer, r.multi_fit_chamfer, r.multi_fit_chamfer / r.single_fit_chamfer]
        )
        pictures += [
            f"### {r.shape}",
            "",
            f"Heads of the multi-head model (Fig. 6): {', '.join(r.head_names)}",
            "",
            f"![heads]({r.pictures['fig6']})",
            "",
            "Targets (top), single-head edits (middle), multi-head edits (bottom); the last column is the"
            " untrained mode (Fig. 7):",
            "",
            f"![edits]({r.pictures['fig7']})",
            "",
        ]
        if any(x > 0 for x in r.target_outside_box):
            reach = ", ".join(f"{x:.3f}" for x in r.target_outside_box)
            pictures += [
                f"Note: the {r.shape} targets reach beyond the meshing box [-1, 1]³ by {reach}. The edits are meshed "
                "inside the box, so their surfaces are cut there, and d_H includes the cut whatever the edit does.",
                "",
            ]
    return "\n".join(
        [
            "# Span enrichment",
            "",
            "Reproduces the paper's sections 4.3–4.4 (Figs. 6–7, Table 2) with `genie-inr study enrichment`.",
            "",
            f"Settings: {settings}",
            "",
            "## Definitions",
            "",
            "- η = ‖ŷ‖²/‖y‖² with ŷ = HΔθ the regularized projection onto the span of head 0's features (with the bias"
            " column), on the edit samples. Three readings: **η_full** (y = sdf_target), **η_def** (y = sdf_target −"
            " sdf_base, the requested deformation) and **η_res** (y = sdf_target − f, what the edit solves).",
            "- d_H: point-to-surface Hausdorff distance between the edited head's zero level set (after the one-shot"
            " edit from y = sdf_target − f) and the target mesh; mean over the three trained-mode targets.",
            "- The paper does not say which η it reports; its values (0.98–0.9999) match η_full, which is near 1 as"
            " soon as the base shape is in span. Its d_H convention is not stated.",
            "",
            "## Table 2 (trained-mode targets, mean of three)",
            "",
            markdown_table(
                [
                    "shape",
                    "η_s (ours)",
                    "d_H^s (ours)",
                    "η_m (ours)",
                    "d_H^m (ours)",
                    "multi better?",
                    "η_s (paper)",
                    "d_H^s (paper)",
                    "η_m (paper)",
                    "d_H^m (paper)",
                ],
                table2,
            ),
            "",
            "## The three η readings (single / multi)",
            "",
            markdown_table(
                [
                    "shape",
                    "single: η_full / η_def / η_res",
                    "multi: η_full / η_def / η_res",
                    "HD: unedited → single → multi",
                ],
                readings,
            ),
            "",
            "## Untrained modes of the same family",
            "",
            markdown_table(
                ["shape", "target", "single: η_def / η_res", "multi: η_def / η_res", "HD: unedited → single → multi"],
                untrained,
            ),
            "",
            "## Trade-off: what enrichment costs the base fit",
            "",
            markdown_table(["shape", "CD head 0, single-head", "CD head 0, multi-head", "ratio"], tradeoff),
            "",
            "## Figures",
            "",
            *pictures,
        ]
    )
