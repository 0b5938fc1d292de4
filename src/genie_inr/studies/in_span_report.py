"""report.md and results.json of the in-span study: our edits beside the paper's Table 3 in-span rows."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from genie_inr.studies.in_span import InSpanEdit
from genie_inr.studies.in_span import __doc__ as IN_SPAN_DOC
from genie_inr.studies.report_files import markdown_table, write_report
from genie_inr.studies.run_record import RunRecord

#: The paper's Table 3, in-span rows: three edits each (CD, HD); its CD/HD conventions are not stated.
PAPER_TABLE3 = {
    "bunny": ([2.07e-5, 2.40e-5, 1.50e-5], [3.3e-3, 1.0e-3, 5.0e-4]),
    "double-torus": ([8.2e-6, 8.3e-6, 2.9e-6], [2.5e-3, 7.0e-4, 1.78e-3]),
}

#: One studied model: its label, its edits, and the picture of targets beside edits.
StudiedModel = tuple[str, Sequence[InSpanEdit], Path]


def _section(label: str, edits: Sequence[InSpanEdit], picture: Path) -> list[str]:
    paper_cd, paper_hd = PAPER_TABLE3.get(label, ([np.nan] * 3, [np.nan] * 3))
    rows = []
    for i, e in enumerate(edits):
        modes = ", ".join(f"{a:+.4f}·m{k}" for k, a in e.coefficients.items())
        pc = paper_cd[i] if i < len(paper_cd) else np.nan
        ph = paper_hd[i] if i < len(paper_hd) else np.nan
        rows.append(
            [
                i + 1,
                modes,
                e.diagnostics.eta,
                e.diagnostics.relative_residual,
                e.distances.chamfer,
                e.distances.hausdorff,
                pc,
                ph,
            ]
        )
    return [
        f"## {label}",
        "",
        markdown_table(
            ["edit", "target", "η", "rel. residual", "CD (ours)", "HD (ours)", "CD (paper)", "HD (paper)"], rows
        ),
        "",
        f"![{label}]({picture.name})",
        "",
    ]


def in_span_markdown(models: Sequence[StudiedModel], settings: Mapping[str, Any]) -> str:
    """Return report.md for the studied ``models``; ``settings`` holds the study's arguments.

    ``settings`` keys: ``edits``, ``modes_per_edit``, ``max_mode``, ``amplitude``, ``n``, ``resolution``, ``seed``.
    """
    s = settings
    sections = [line for label, edits, picture in models for line in _section(label, edits, picture)]
    return "\n".join(
        [
            "# In-span one-shot edits",
            "",
            "Reproduces the paper's section 4.2 (Fig. 5, Table 3 in-span rows) with `genie-inr study in-span`.",
            "",
            "## Protocol",
            "",
            (IN_SPAN_DOC or "").split("\n\n", 1)[1].strip(),
            "",
            f"Settings: {s['edits']} edits per model, {s['modes_per_edit']} modes each among the top {s['max_mode']},"
            f" amplitudes ±U(0.5, 1)·{s['amplitude']} (SDF units), N = {s['n']:,} volumetric samples,"
            f" grid {s['resolution']}³, seed {s['seed']}. CD = mean d(a, B) + mean d(b, A) and HD = max of both"
            " one-sided maxima, with point-to-surface distances on 100,000 points per mesh. The paper does not state"
            " its CD/HD conventions, so its numbers are comparable to ours in order of magnitude only.",
            "",
            *sections,
            "**Reading.** The one-shot update recovers in-span targets exactly up to the ridge and float32 weight"
            " rounding; what remains in CD/HD is the difference between the float32 grid-feature field of the"
            " target and the float32 network evaluation of the edited checkpoint.",
        ]
    )


def write_in_span_report(
    out: Path, models: Sequence[StudiedModel], settings: Mapping[str, Any], run: RunRecord
) -> tuple[Path, Path]:
    """Write report.md and results.json (settings, run record, every edit) into ``out``; return both paths."""
    results = {
        label: [
            {
                "coefficients": {str(k): a for k, a in e.coefficients.items()},
                **e.diagnostics.to_dict(),
                **{f"distance_{k}": v for k, v in e.distances.to_dict().items()},
            }
            for e in edits
        ]
        for label, edits, _ in models
    }
    return write_report(
        out, in_span_markdown(models, settings), {"settings": dict(settings), "run": run.to_dict(), "results": results}
    )
