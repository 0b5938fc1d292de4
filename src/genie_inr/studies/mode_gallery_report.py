"""report.md and results.json of the mode gallery (paper Fig. 3)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

from genie_inr.studies.mode_gallery import GalleryEntry
from genie_inr.studies.mode_gallery import __doc__ as GALLERY_DOC
from genie_inr.studies.report_files import markdown_table, write_report
from genie_inr.studies.run_record import RunRecord


def gallery_markdown(model_name: str, n: int, entries: Sequence[GalleryEntry], picture: Path) -> str:
    """Return report.md of a gallery of ``model_name`` whose Gram used ``n`` volumetric samples."""
    rows = [
        [e.mode, e.eigenvalue, e.requested_amplitude, e.amplitude, e.alpha, "yes" if e.clean else "no"] for e in entries
    ]
    return "\n".join(
        [
            f"# Mode gallery: {model_name}",
            "",
            "Reproduces the paper's Fig. 3 with `genie-inr study modes`. Modes are eigenvectors of the Gram of the"
            f" penultimate features (with the bias column) over N = {n:,} volumetric samples, largest first.",
            "",
            "## How the amplitude is set",
            "",
            (GALLERY_DOC or "").split("\n\n", 1)[1].strip(),
            "",
            markdown_table(["mode", "eigenvalue", "requested rms", "used rms", "alpha (on v_k)", "clean"], rows),
            "",
            f"![mode gallery]({picture.name})",
        ]
    )


def write_gallery_report(
    out: Path,
    model: Path,
    n: int,
    resolution: int,
    entries: Sequence[GalleryEntry],
    picture: Path,
    run: RunRecord,
) -> tuple[Path, Path]:
    """Write report.md and results.json of the gallery of checkpoint ``model`` into ``out``; return both paths."""
    return write_report(
        out,
        gallery_markdown(model.name, n, entries, picture),
        {
            "model": str(model),
            "n": n,
            "resolution": resolution,
            "modes": [asdict(e) for e in entries],
            "run": run.to_dict(),
        },
    )
