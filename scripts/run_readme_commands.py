"""Run every ``bash`` block of the README, in order, in a fresh clone: the README's commands work as written.

    python scripts/run_readme_commands.py [--keep] [--dry-run] [--timeout 3600]

The blocks are joined into one bash script (``set -euo pipefail``), so files one command writes are there for
the next, as in a reader's shell. A few lines are changed on the way, each by a rule in ``RULES`` below that says
why: the test command itself (CI runs it), GPU-only lines, and placeholders are skipped; studies and the
two-minute fits run at a small scale (same command, same outputs, fewer samples); ``view`` is started in the
background, waited for, and stopped with SIGINT. Every other line runs exactly as written.

The clone is of the committed HEAD (uncommitted changes are not in it). Its ``.venv`` is a link to this
checkout's, when there is one and the set-up's files are unchanged, so ``make demo`` finds the set-up done;
``PYTHONPATH`` puts the clone's own ``src`` first. ``../shared`` next to the clone links to this checkout's
``../shared`` (the authors' models), when there is one.
"""

from __future__ import annotations

import argparse
import filecmp
import os
import re
import shlex
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Rule:
    """How to run README lines matching ``pattern`` (a regex searched in the command, comments excluded)."""

    pattern: str
    why: str
    skip: bool = False
    append: str = ""
    """Arguments added at the end of the command (later options win in argparse)."""


RULES = (
    Rule(r"^make test$", "the test command itself: CI runs it (.ci/run) before this script", skip=True),
    Rule(r"--preset paper|--device cuda", "for a GPU", skip=True),
    Rule(r"^genie-inr study compare model\.safetensors", "placeholders for your own model and targets", skip=True),
    Rule(r"--points scan\.ply", "a placeholder for your own scan", skip=True),
    Rule(r"^genie-inr study external", "16 minutes on 2 cores and no smaller scale; tests/studies cover it", skip=True),
    Rule(r"^genie-inr study compare ear-models", "fits four quick-preset models (15 minutes)", skip=True),
    Rule(r"^genie-inr fit (?!.*--preset)", "fits at the test preset (seconds, not minutes)", append="--preset test"),
    Rule(r"^genie-inr fit .*--preset quick", "fits at the test preset (seconds, not minutes)", append="--preset test"),
    Rule(r"^genie-inr mesh .*--resolution 256", "a 64^3 grid instead of 256^3", append="--resolution 64"),
    Rule(r"^genie-inr study stability", "small scale", append="--scale test"),
    Rule(r"^genie-inr study enrichment", "small scale", append="--scale test"),
    Rule(r"^genie-inr study modes", "small scale", append="--n 5000 --resolution 48"),
    Rule(r"^genie-inr study in-span", "small scale", append="--n 5000 --resolution 48 --edits 1"),
    Rule(
        r"^genie-inr study compare",
        "small scale",
        append="--n 5000 --surface-points 500 --steps 20 --resolution 48 --metric-samples 5000",
    ),
)

VIEW_TEMPLATE = """{command} --port 0 > readme-view.log 2>&1 &
view_pid=$!
for _ in $(seq 600); do
    grep -q "editor ready" readme-view.log && break
    kill -0 "$view_pid" 2>/dev/null || {{ cat readme-view.log; exit 1; }}
    sleep 1
done
grep "editor ready" readme-view.log
kill -INT "$view_pid"
wait "$view_pid"
grep "editor stopped" readme-view.log"""


def bash_blocks(markdown: str) -> list[str]:
    """Return the contents of the ```bash fenced blocks of ``markdown``, in order."""
    return re.findall(r"^```bash\n(.*?)^```", markdown, flags=re.M | re.S)


def command_lines(block: str) -> list[str]:
    """Return the block's commands: continuation lines joined, blank lines and whole-line comments dropped."""
    joined = re.sub(r"\s*\\\n\s*", " ", block)
    return [line.strip() for line in joined.splitlines() if line.strip() and not line.strip().startswith("#")]


def command_of(line: str) -> str:
    """Return ``line`` without its trailing comment (the README puts one after two spaces or more)."""
    return re.split(r"\s+#", line, maxsplit=1)[0].strip()


def rule_for(command: str) -> Rule | None:
    """Return the first rule whose pattern matches ``command``, or None (run as written)."""
    return next((rule for rule in RULES if re.search(rule.pattern, command)), None)


def readme_script(markdown: str) -> tuple[str, list[str]]:
    """Return the bash script that runs the README's commands, and one line per command saying how it runs."""
    parts = ["set -euo pipefail", 'say() { printf "\\n[readme %4ds] %s\\n" "$SECONDS" "$*"; }']
    plan = []
    for block in bash_blocks(markdown):
        for line in command_lines(block):
            command = command_of(line)
            rule = rule_for(command)
            if rule is not None and rule.skip:
                plan.append(f"skip  {command}  ({rule.why})")
                parts.append(f"say {shlex.quote(f'skipped: {command} ({rule.why})')}")
                continue
            run = f"{command} {rule.append}" if rule is not None and rule.append else command
            plan.append(f"run   {run}" + (f"  ({rule.why})" if rule is not None else ""))
            parts.append(f"say {shlex.quote(run)}")
            parts.append(VIEW_TEMPLATE.format(command=run) if run.startswith("genie-inr view ") else run)
    parts.append('say "every README command ran"')
    return "\n".join(parts) + "\n", plan


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dry-run", action="store_true", help="print how each command would run, run nothing")
    parser.add_argument("--keep", action="store_true", help="keep the temporary clone and print where it is")
    parser.add_argument("--timeout", type=float, default=3600.0, help="seconds for all commands (default 3600)")
    args = parser.parse_args()

    script, plan = readme_script((ROOT / "README.md").read_text(encoding="utf-8"))
    print("\n".join(plan))
    if args.dry_run:
        return 0
    tmp = Path(tempfile.mkdtemp(prefix="genie-readme-"))
    clone = tmp / "genie-inr"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    # This checkout's set-up, made current (a no-op when it is), lends the clone its .venv; only when the files
    # the set-up is keyed on are the same in both, or the clone's setup.sh would reinstall into this one's venv.
    keyed = ("pyproject.toml", "constraints.txt", "setup.sh")
    if (ROOT / ".venv").is_dir() and all(filecmp.cmp(ROOT / f, clone / f, shallow=False) for f in keyed):
        subprocess.run(["bash", str(ROOT / "setup.sh")], check=True)
        (clone / ".venv").symlink_to(ROOT / ".venv")
    if (ROOT.parent / "shared").is_dir():
        (tmp / "shared").symlink_to(ROOT.parent / "shared")
    (clone / "readme-commands.sh").write_text(script, encoding="utf-8")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(clone / "src"), os.environ.get("PYTHONPATH")])))
    # The interpreter running this script is the environment the commands use, as an activated venv would be.
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    t0 = time.perf_counter()
    try:
        code = subprocess.run(["bash", "readme-commands.sh"], cwd=clone, env=env, timeout=args.timeout).returncode
    except subprocess.TimeoutExpired:
        print(f"README commands: timed out after {args.timeout:.0f} s", file=sys.stderr)
        code = 124
    print(f"README commands: exit {code} after {time.perf_counter() - t0:.0f} s in {clone}")
    if not args.keep:
        subprocess.run(["rm", "-rf", str(tmp)], check=False)
    return code


if __name__ == "__main__":
    sys.exit(main())
