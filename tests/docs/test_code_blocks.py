"""Every shell and Python block of README.md and docs/ either runs in CI (scripts/run_readme_commands.py, from a
fresh clone) or is marked ``<!-- ci: skip: REASON -->`` with a reason; this file counts and checks the marks."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

#: Blocks marked ``<!-- ci: skip: REASON -->`` in README.md and docs/ (GPU, several nodes, benchmarks, long studies,
#: set-up steps CI does another way). Skipping a block is a decision: change this number with the mark.
SKIPPED_BLOCKS = 35


def all_pages() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def test_markers_before_a_block_are_parsed(runner):
    markdown = (
        "text\n\n<!-- ci: skip: needs a GPU -->\n```bash\ngenie-inr fit bunny --device cuda\n```\n\n"
        "<!-- ci: --preset test -->\n\n```bash\ngenie-inr fit bunny -o b.safetensors\n```\n\n"
        "<!-- ci: skip -->\n```python\nprint(1)\n```\n\n```text\nnot run\n```\n"
        "  ```python\n  print(2)\n  ```\n"
    )
    blocks = runner.code_blocks(markdown)
    assert [(b.language, b.skip_reason, b.extra_args, b.indented) for b in blocks] == [
        ("bash", "needs a GPU", "", False),
        ("bash", None, "--preset test", False),
        ("python", "", "", False),
        ("text", None, "", False),
        ("python", None, "", True),
    ]
    assert blocks[4].body == "print(2)\n"
    script, plan = runner.page_script(markdown, "page")
    assert plan == [
        "skip  bash block at line 4  (needs a GPU)",
        "run   genie-inr fit bunny -o b.safetensors --preset test --preset test  "
        "(fits at the test preset (seconds, not minutes); marked in the page)",
        "skip  python block at line 15  (NO REASON GIVEN)",
        "run   python block at line 22",
    ]
    assert "print(2)" in script and "genie-inr fit bunny --device cuda" not in script.replace("skipped", "")


def test_every_skipped_block_says_why_and_the_count_is_known(runner):
    skipped = []
    for page in all_pages():
        for block in runner.code_blocks(page.read_text(encoding="utf-8")):
            if block.runnable and block.skip_reason is not None:
                assert len(block.skip_reason) >= 10, f"{page.relative_to(ROOT)}:{block.line}: a skip needs a reason"
                skipped.append(f"{page.relative_to(ROOT)}:{block.line}: {block.skip_reason}")
    assert len(skipped) == SKIPPED_BLOCKS, "\n".join(skipped)


def test_every_marker_belongs_to_a_block_and_every_fence_has_a_language(runner):
    for page in all_pages():
        markdown = page.read_text(encoding="utf-8")
        blocks = runner.code_blocks(markdown)
        markers = re.findall(r"<!--\s*ci:", markdown)
        assert len(markers) == sum(b.marker is not None for b in blocks), (
            f"{page}: a ci marker not right before a block"
        )
        assert all(b.language for b in blocks), f"{page}: a fenced block without a language"
        assert markdown.count("```") == 2 * len(blocks), f"{page}: an unclosed or unparsed fence"


def test_every_page_script_parses_and_runs_something(runner, tmp_path):
    pages = runner.pages()
    assert pages[0] == ROOT / "README.md" and len(pages) >= 15
    bash = shutil.which("bash") or "bash"
    for page in pages:
        script, plan = runner.page_script(page.read_text(encoding="utf-8"), page.name)
        assert plan, page
        path = tmp_path / f"{page.stem}.sh"
        path.write_text(script, encoding="utf-8")
        check = subprocess.run([bash, "-n", str(path)], capture_output=True, text=True)
        assert check.returncode == 0, (page, check.stderr)


def test_every_rule_changes_some_command_of_the_readme_or_the_docs(runner):
    commands = [
        runner.command_of(line)
        for page in runner.pages()
        for block in runner.bash_blocks(page.read_text(encoding="utf-8"))
        for line in runner.command_lines(block)
    ]
    for rule in runner.RULES:  # no stale rule
        assert any(runner.rule_for(c) is rule for c in commands), rule.pattern
