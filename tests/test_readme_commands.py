"""The README's command blocks: every line has a way to run in CI (scripts/run_readme_commands.py runs them).

The docs pages' blocks are checked in tests/docs/test_code_blocks.py."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_readme_commands_start_with_the_two_commands_and_the_script_parses(runner, tmp_path):
    markdown = (ROOT / "README.md").read_text(encoding="utf-8")
    commands = [
        runner.command_of(line) for block in runner.bash_blocks(markdown) for line in runner.command_lines(block)
    ]
    assert commands[:2] == ["make demo", "make test"]  # the first screen: two commands
    script, plan = runner.readme_script(markdown)
    shell_plan = [line for line in plan if "python block" not in line]
    assert len(shell_plan) == len(commands) and plan[1].startswith("skip  make test")
    assert sum(line.startswith("run   genie-inr view ") for line in plan) == 1
    assert any(line.startswith("run   python block") for line in plan)  # the README's Python example runs too
    # The download of the authors' model is the form a user runs; CI, offline, copies the same file instead.
    assert any(c.startswith("curl -LO https://raw.githubusercontent.com/baskargroup/GENIE/") for c in commands)
    assert "cp ../shared/models/bunny_ear_movement_two_head.json ." in script
    path = tmp_path / "readme.sh"
    path.write_text(script, encoding="utf-8")
    assert subprocess.run([shutil.which("bash") or "bash", "-n", str(path)], capture_output=True).returncode == 0


def test_command_lines_join_continuations_and_drop_comments(runner):
    block = "# a comment\ngenie-inr deform bunny --brush grab \\\n    --steps 5 -o ear-pull   # trailing\n\nmake demo\n"
    lines = runner.command_lines(block)
    assert [runner.command_of(line) for line in lines] == [
        "genie-inr deform bunny --brush grab --steps 5 -o ear-pull",
        "make demo",
    ]
