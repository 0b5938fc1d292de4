"""Run a tutorial notebook of docs/tutorials as a reader would, and read back the pictures it showed.

The notebooks are stored without outputs (checked here); :func:`run_tutorial` executes a copy with nbclient in a
fresh kernel whose working folder is the test's temporary folder, on the thread count this pytest worker was
given (``OMP_NUM_THREADS``, so two workers do not oversubscribe two cores), and returns the executed notebook.
"""

from __future__ import annotations

import base64
from pathlib import Path

import nbformat
import pytest
import torch
from nbclient import NotebookClient

TUTORIALS = Path(__file__).resolve().parents[2] / "docs" / "tutorials"
#: Seconds one cell may take before the run fails (the slowest takes a few seconds on two idle cores).
CELL_TIMEOUT = 600


def run_tutorial(name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> nbformat.NotebookNode:
    """Execute ``docs/tutorials/NAME`` in a new kernel in ``tmp_path``; return the executed notebook."""
    nb = nbformat.read(TUTORIALS / name, as_version=4)
    stored = [i for i, c in enumerate(nb.cells) if c.cell_type == "code" and (c.outputs or c.execution_count)]
    assert stored == [], f"{name} is stored with outputs in cells {stored}: clear them before committing"
    monkeypatch.setenv("OMP_NUM_THREADS", str(torch.get_num_threads()))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    client = NotebookClient(
        nb, timeout=CELL_TIMEOUT, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}
    )
    client.execute()
    return nb


def shown_pictures(nb: nbformat.NotebookNode, folder: Path) -> list[Path]:
    """Write every PNG the notebook displayed into ``folder``, in order; return their paths."""
    paths = []
    for cell in nb.cells:
        for output in cell.get("outputs", []):
            data = output.get("data", {})
            if "image/png" in data:
                path = folder / f"shown-{len(paths)}.png"
                path.write_bytes(base64.b64decode(data["image/png"]))
                paths.append(path)
    return paths


def printed_text(nb: nbformat.NotebookNode) -> str:
    """Return everything the notebook's cells printed, in order."""
    return "".join(o.get("text", "") for c in nb.cells for o in c.get("outputs", []) if o.get("name") == "stdout")
