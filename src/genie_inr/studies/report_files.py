"""Writing a study's outputs: report.md, results.json and Markdown tables."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from genie_inr.io import atomic_output_path, check_output_folder, write_json


def prepare_output_folder(out: str | Path) -> Path:
    """Create the study's output folder (its parent must exist) and return it."""
    folder = check_output_folder(out)
    folder.mkdir(exist_ok=True)
    return folder


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """Return a Markdown table; floats are written with 4 significant digits (or as 'n/a' when NaN)."""

    def cell(v: Any) -> str:
        if isinstance(v, float):
            return "n/a" if math.isnan(v) else f"{v:.4g}"
        return str(v)

    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in rows]
    return "\n".join(lines)


def write_report(folder: Path, markdown: str, results: dict[str, Any]) -> tuple[Path, Path]:
    """Write ``report.md`` and ``results.json`` into ``folder`` atomically; return both paths."""
    report = folder / "report.md"
    with atomic_output_path(report) as tmp:
        tmp.write_text(markdown.rstrip() + "\n", encoding="utf-8")
    return report, write_json(folder / "results.json", results)
