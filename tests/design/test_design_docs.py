"""docs/design-space.md shows the examples that bench/design_space_examples.py runs, word for word."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_docs_examples_are_the_measured_script():
    doc = (ROOT / "docs" / "design-space.md").read_text()
    block = re.search(r"```python\n(.*?)```", doc, re.S)
    assert block is not None
    script = (ROOT / "bench" / "design_space_examples.py").read_text()
    example = script.split("# --- docs example: start ---\n")[1].split("# --- docs example: end ---")[0]
    assert block.group(1).strip() == example.strip()
