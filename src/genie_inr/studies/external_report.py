"""report.md of the external-edit study: the paper's Table 3 external rows beside ours."""

from __future__ import annotations

from pathlib import Path

from genie_inr.io import atomic_output_path
from genie_inr.studies.external_edits import ExternalStudyResult

#: Table 3 of the paper, external-edit rows: (CD, HD), conventions not stated there.
PAPER_TABLE3_EXTERNAL = {
    "ear lift interp. 1": (9.21e-3, 1.04e-1),
    "ear lift interp. 2": (1.06e-2, 1.43e-1),
    "ear lift interp. 3": (1.21e-2, 1.73e-1),
    "ear pull interp. 1": (7.77e-3, 3.30e-2),
    "ear pull interp. 2": (7.66e-3, 2.68e-2),
    "ear pull extrap.": (8.45e-3, 3.43e-2),
    "reference head 0": (7.0e-3, 2.5e-2),
}

CONVENTIONS = (
    "The paper does not define its Chamfer (CD) and Hausdorff (HD) distances: not whether CD is a sum "
    "or a mean of the two directions, whether distances are squared, to points or to surfaces, how many "
    "samples, or in which frame. Ours are point-to-surface, as in docs/conventions.md: CD is the sum of "
    "the two one-sided mean distances (unsquared), HD the larger one-sided maximum, from uniform surface "
    "samples on each mesh, in the normalized [-1, 1]^3 frame (longest side of the bunny 1.8). "
    "The columns are therefore comparable in order of magnitude only."
)


def _f(x: float | None) -> str:
    return "" if x is None else f"{x:.2e}"


def write_external_report(path: Path, result: ExternalStudyResult, command: str) -> Path:
    """Write report.md for ``result``; ``command`` is the command line that produced it."""
    cfg = result.scale
    rows = {(r.row, r.model): r for r in result.rows}
    multi = [r for r in result.rows if r.model != "single-head"]
    lines = [
        "# External edits: ear lift and ear pull (paper Sec. 4.5, Table 3 external rows)",
        "",
        f"Produced by `{command}` in {result.seconds:.0f} s.",
        "",
        "Sequences authored with `genie-inr deform` on the closed Stanford bunny (normalized frame): "
        f"ear lift = hinge bend of both ears, {cfg.ear_lift_steps} meshes, heads on the first and last; "
        f"ear pull = bi-scale grab Kelvinlet of one ear, {cfg.ear_pull_steps} meshes, heads on steps "
        f"{', '.join(map(str, cfg.ear_pull_trained))}. Every edit is one closed-form solve from head 0 with "
        f"y = sdf_target - f_0 on N = {cfg.edit_samples:,} samples; meshes at {cfg.resolution}^3; "
        f"distances from {cfg.metric_samples:,} samples per surface.",
        "",
        "## Table 3, external rows",
        "",
        CONVENTIONS,
        "",
        "| row | target step | paper CD | paper HD | ours CD | ours HD | head 0 unedited CD | head 0 unedited HD "
        "| single-head edit CD | single-head edit HD | eta |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in multi:
        paper = PAPER_TABLE3_EXTERNAL.get(r.row, (None, None))
        s = rows.get((r.row, "single-head"))
        lines.append(
            f"| {r.row} | {r.target_step} | {_f(paper[0])} | {_f(paper[1])} | {_f(r.chamfer)} | {_f(r.hausdorff)} "
            f"| {_f(r.chamfer_unedited)} | {_f(r.hausdorff_unedited)} | {_f(s.chamfer if s else None)} "
            f"| {_f(s.hausdorff if s else None)} | {r.eta:.4f} |"
        )
    ref = result.reference.get("reference head 0", {})
    paper = PAPER_TABLE3_EXTERNAL["reference head 0"]
    lines.append(
        f"| reference head 0 (ear-pull model vs original) | 0 | {_f(paper[0])} | {_f(paper[1])} "
        f"| {_f(ref.get('chamfer'))} | {_f(ref.get('hausdorff'))} | | | | | |"
    )
    lines += [
        "",
        "*head 0 unedited*: the same model's head 0 measured against the target, before any edit. "
        "*single-head edit*: the same one-shot edit from a model with one head, fit to the undeformed bunny.",
        "",
        "Other references: "
        + "; ".join(f"{k}: CD {_f(v['chamfer'])}, HD {_f(v['hausdorff'])}" for k, v in result.reference.items()),
        "",
    ]
    extrap = rows.get(("ear pull extrap.", "multi-head"))
    if extrap is not None:
        better = extrap.chamfer < extrap.chamfer_unedited and extrap.hausdorff < extrap.hausdorff_unedited
        lines += [
            "## Does the edit help on the extrapolated ear pull?",
            "",
            f"Edit: CD {_f(extrap.chamfer)}, HD {_f(extrap.hausdorff)}; unedited head 0: "
            f"CD {_f(extrap.chamfer_unedited)}, HD {_f(extrap.hausdorff_unedited)}. "
            + (
                "The edit recovers the extrapolated shape better than head 0 is from it, on both measures."
                if better
                else "The edit does NOT beat the unedited head 0 on both measures; see docs/external-edits.md."
            ),
            "",
        ]
    lines += ["## Figures", ""]
    lines += [f"![{name}]({name})" for name in result.figures]
    if result.authors:
        lines += [
            "",
            "## The authors' two-head bunny-ear model",
            "",
            "One-shot edits from head 0 toward the head blend (1 - t) f_0 + t f_1 (t = 1.25 extrapolates). "
            "The blends lie in the span of the features, so eta is 1 up to the ridge; distances are from the "
            "edit's mesh to the mesh of the blended parameters themselves.",
            "",
            "| t | eta | CD to blend | HD to blend |",
            "| --- | --- | --- | --- |",
        ]
        lines += [
            f"| {a['t']:g} | {a['eta']:.6f} | {_f(a['chamfer_to_blend'])} | {_f(a['hausdorff_to_blend'])} |"
            for a in result.authors
        ]
    lines += ["", "## Fits", ""]
    for name, fit in result.fits.items():
        if "checkpoint" in fit:
            lines.append(f"- {name}: reused `{fit['checkpoint']}`")
        else:
            heads = [str(h) for h in fit["heads"]]  # type: ignore[attr-defined]
            lines.append(
                f"- {name}: {len(heads)} heads ({', '.join(heads)}), {fit['seconds']:.0f} s, "
                f"final loss {fit['final_loss']:.2e}"
            )
    lines.append("")
    with atomic_output_path(path) as tmp:
        tmp.write_text("\n".join(lines), encoding="utf-8")
    return path
