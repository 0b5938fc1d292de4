"""JSON outputs, written atomically."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from genie_inr.io.atomic_file import atomic_output_path


def write_json(path: str | os.PathLike[str], data: Any) -> Path:
    """Write ``data`` as indented JSON to ``path`` atomically. Return the path."""
    out = Path(path)
    with atomic_output_path(out) as tmp:
        tmp.write_text(json.dumps(data, indent=2, sort_keys=False) + "\n", encoding="utf-8")
    return out
