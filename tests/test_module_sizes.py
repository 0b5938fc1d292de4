"""Files a newcomer can hold in their head: no module of the library is longer than 500 lines (STYLE.md)."""

from __future__ import annotations

from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "genie_inr"
MAX_LINES = 500


def test_no_module_in_src_is_longer_than_500_lines():
    modules = sorted(SRC.rglob("*.py"))
    assert SRC / "__init__.py" in modules and SRC / "mesh" / "narrow_band.py" in modules  # the package is there
    lengths = {str(path.relative_to(SRC)): len(path.read_text(encoding="utf-8").splitlines()) for path in modules}
    too_long = {name: lines for name, lines in lengths.items() if lines > MAX_LINES}
    assert too_long == {}, f"split these modules by concept, {MAX_LINES} lines at most: {too_long}"
