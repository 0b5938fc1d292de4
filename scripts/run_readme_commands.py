"""Run every shell and Python block of README.md and of the docs pages, each page in a fresh clone.

    python scripts/run_readme_commands.py [--worktree] [--only PAGE ...] [--keep] [--dry-run] [--timeout 3600]

A page's blocks are joined, in order, into one bash script (``set -euo pipefail``), so files one command
writes are there for the next, as in a reader's shell; each ``python`` block runs as its own script at its
place in that order. README.md runs first, then every page under docs/ in the order of its path, each in a
clone of its own, so no page depends on another page's files.

A few lines are changed on the way, each by a rule in ``RULES`` below that says why: the test command itself
(CI runs it), GPU-only lines, placeholders and the download of the authors' model (CI has no network) are
skipped or replaced; studies and the two-minute fits run at a small scale (same command, same outputs, fewer
samples); ``view`` is started in the background, waited for, and stopped with SIGINT. A page can say more in
an HTML comment on the line before a block:

- ``<!-- ci: skip: REASON -->``: the block does not run, for the stated reason (a GPU, two nodes, ...);
- ``<!-- ci: ARGS -->``: ARGS are appended to every command of the block (later options win in argparse),
  e.g. ``<!-- ci: --preset test -->``.

Every other line runs exactly as written. ``--dry-run`` prints the plan: one line per command or Python block,
``run`` or ``skip`` with the reason.

The clone is of the committed HEAD, or with ``--worktree`` a copy of this checkout's working tree (tracked and
untracked files that git does not ignore), to try uncommitted changes. Its ``.venv`` is a link to this
checkout's, when there is one and the set-up's files are unchanged, so ``make demo`` finds the set-up done;
``PYTHONPATH`` puts the clone's own ``src`` first. ``../shared`` next to each clone links to this checkout's
``../shared`` (the authors' models), when there is one.
"""

from __future__ import annotations

import argparse
import filecmp
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

SHELL_LANGUAGES = ("bash", "sh", "shell", "console")
PYTHON_LANGUAGES = ("python", "py")


@dataclass(frozen=True)
class Rule:
    """How to run lines matching ``pattern`` (a regex searched in the command, comments excluded)."""

    pattern: str
    why: str
    skip: bool = False
    append: str = ""
    """Arguments added at the end of the command (later options win in argparse)."""
    replace: str = ""
    """A command run in place of the matched one."""


RULES = (
    Rule(r"^make test$", "the test command itself: CI runs it (.ci/run) before this script", skip=True),
    Rule(r"--preset paper|--device cuda|--scale paper", "for a GPU", skip=True),
    Rule(
        r"^curl -LO https://raw\.githubusercontent\.com/baskargroup/GENIE/main/public/models/"
        r"bunny_ear_movement_two_head\.json$",
        "CI has no network: the project's unchanged copy of that file",
        replace="cp ../shared/models/bunny_ear_movement_two_head.json .",
    ),
    Rule(r"^genie-inr study external", "16 minutes on 2 cores and no smaller scale; tests/studies cover it", skip=True),
    Rule(r"^genie-inr study compare ear-models", "fits four quick-preset models (15 minutes)", skip=True),
    Rule(r"^genie-inr fit (?!.*--preset)", "fits at the test preset (seconds, not minutes)", append="--preset test"),
    Rule(r"^genie-inr fit .*--preset quick", "fits at the test preset (seconds, not minutes)", append="--preset test"),
    Rule(r"^genie-inr mesh ", "a 64^3 grid: seconds instead of a minute", append="--resolution 64"),
    Rule(r"^genie-inr (?:modes|edit) ", "20,000 samples instead of 50,000-120,000", append="--n 20000"),
    Rule(r"^genie-inr metrics ", "20,000 points per surface instead of 100,000", append="--metric-samples 20000"),
    Rule(r"^genie-inr view ", "a 64^3 grid", append="--resolution 64"),
    Rule(r"^genie-inr study stability", "small scale", append="--scale test"),
    Rule(r"^genie-inr study enrichment", "small scale", append="--scale test"),
    Rule(r"^genie-inr study architectures", "small scale", append="--scale test"),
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

FENCE = re.compile(r"^(?P<indent>[ \t]*)```(?P<lang>[\w+-]*)[^\n]*\n(?P<body>.*?)^(?P=indent)```[ \t]*$", re.M | re.S)
MARKER = re.compile(r"<!--\s*ci:\s*(?P<text>[^\n]*?)\s*-->\Z")


@dataclass(frozen=True)
class Block:
    """A fenced code block of a page: its language, its text and the ``<!-- ci: ... -->`` marker before it."""

    language: str
    body: str
    marker: str | None
    line: int
    indented: bool

    @property
    def runnable(self) -> bool:
        return self.language in SHELL_LANGUAGES or self.language in PYTHON_LANGUAGES

    @property
    def skip_reason(self) -> str | None:
        """The reason of a ``<!-- ci: skip: REASON -->`` marker ('' when it gives none), else None."""
        if self.marker is None or not re.match(r"skip\b", self.marker):
            return None
        return re.sub(r"^skip\s*:?\s*", "", self.marker).strip()

    @property
    def extra_args(self) -> str:
        return "" if self.marker is None or self.skip_reason is not None else self.marker


def code_blocks(markdown: str) -> list[Block]:
    """Return every fenced block of ``markdown``, in order, with the ``ci`` marker on the lines just before it."""
    blocks = []
    for match in FENCE.finditer(markdown):
        before = markdown[: match.start()]
        marker = MARKER.search(before.rstrip())  # only a marker right before the fence (blank lines allowed)
        text = marker.group("text") if marker else None
        indent = match.group("indent")
        body = "".join(line[len(indent) :] + "\n" for line in match.group("body").splitlines())
        blocks.append(Block(match.group("lang").lower(), body, text, before.count("\n") + 1, indented=bool(indent)))
    return blocks


def bash_blocks(markdown: str) -> list[str]:
    """Return the contents of the shell blocks of ``markdown``, in order."""
    return [block.body for block in code_blocks(markdown) if block.language in SHELL_LANGUAGES]


def command_lines(block: str) -> list[str]:
    """Return the block's commands: continuation lines joined, blank lines and whole-line comments dropped."""
    joined = re.sub(r"\s*\\\n\s*", " ", block)
    return [line.strip() for line in joined.splitlines() if line.strip() and not line.strip().startswith("#")]


def command_of(line: str) -> str:
    """Return ``line`` without its trailing comment (the pages put one after two spaces or more)."""
    return re.split(r"\s+#", line, maxsplit=1)[0].strip()


def rule_for(command: str) -> Rule | None:
    """Return the first rule whose pattern matches ``command``, or None (run as written)."""
    bare = re.sub(r"^(?:\w+=\S*\s+)+", "", command)  # environment assignments before the command
    return next((rule for rule in RULES if re.search(rule.pattern, bare)), None)


def page_script(markdown: str, label: str = "readme") -> tuple[str, list[str]]:
    """Return the bash script that runs a page's blocks, and one line per command or Python block: how it runs."""
    parts = ["set -euo pipefail", f'say() {{ printf "\\n[{label} %4ds] %s\\n" "$SECONDS" "$*"; }}']
    plan = []
    for number, block in enumerate(code_blocks(markdown)):
        if not block.runnable:
            continue
        where = f"line {block.line}"
        if block.skip_reason is not None:
            plan.append(f"skip  {block.language} block at {where}  ({block.skip_reason or 'NO REASON GIVEN'})")
            parts.append(f"say {shlex.quote(f'skipped: {block.language} block at {where} ({block.skip_reason})')}")
            continue
        if block.language in PYTHON_LANGUAGES:
            name = f"ci-block-{number}.py"
            plan.append(f"run   python block at {where}")
            parts.append(f"say {shlex.quote(f'python block at {where}')}")
            parts.append(f"cat > {name} <<'GENIE_INR_CI_BLOCK'\n{block.body}GENIE_INR_CI_BLOCK")
            parts.append(f"python {name}")
            continue
        for line in command_lines(block.body):
            command = command_of(line)
            rule = rule_for(command)
            if rule is not None and rule.skip:
                plan.append(f"skip  {command}  ({rule.why})")
                parts.append(f"say {shlex.quote(f'skipped: {command} ({rule.why})')}")
                continue
            run = rule.replace if rule is not None and rule.replace else command
            if rule is not None and rule.append:
                run = f"{run} {rule.append}"
            if block.extra_args:
                run = f"{run} {block.extra_args}"
            reasons = [
                r for r in (rule.why if rule is not None else "", "marked in the page" * bool(block.extra_args)) if r
            ]
            plan.append(f"run   {run}" + (f"  ({'; '.join(reasons)})" if reasons else ""))
            parts.append(f"say {shlex.quote(run)}")
            parts.append(VIEW_TEMPLATE.format(command=run) if run.startswith("genie-inr view ") else run)
    parts.append(f'say "every {label} block ran"')
    return "\n".join(parts) + "\n", plan


def readme_script(markdown: str) -> tuple[str, list[str]]:
    """Return the bash script that runs the README's blocks, and one line per command saying how it runs."""
    return page_script(markdown, "readme")


def pages() -> list[Path]:
    """Return README.md and every Markdown page under docs/ that has a runnable block, README first."""
    docs = sorted(p for p in (ROOT / "docs").rglob("*.md") if any(b.runnable for b in code_blocks(p.read_text())))
    return [ROOT / "README.md", *docs]


def _copy_worktree(clone: Path) -> None:
    """Copy this checkout's tracked and untracked, not ignored files to ``clone``, and make it a git repository."""
    listed = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT,
        check=True,
        capture_output=True,
    ).stdout.split(b"\0")
    for name in filter(None, (entry.decode() for entry in listed)):
        source = ROOT / name
        if source.is_file():
            (clone / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, clone / name)
    subprocess.run(["git", "init", "-q"], cwd=clone, check=True)


def _fresh_clone(tmp: Path, worktree: bool) -> Path:
    clone = tmp / "genie-inr"
    if worktree:
        clone.mkdir(parents=True)
        _copy_worktree(clone)
    else:
        subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    # This checkout's set-up, made current (a no-op when it is), lends the clone its .venv; only when the files
    # the set-up is keyed on are the same in both, or the clone's setup.sh would reinstall into this one's venv.
    keyed = ("pyproject.toml", "constraints.txt", "setup.sh", "src/genie_inr/version.py")
    if (ROOT / ".venv").is_dir() and all(filecmp.cmp(ROOT / f, clone / f, shallow=False) for f in keyed):
        subprocess.run(["bash", str(ROOT / "setup.sh")], check=True, stdout=subprocess.DEVNULL)
        (clone / ".venv").symlink_to(ROOT / ".venv")
    if (ROOT.parent / "shared").is_dir():
        (tmp / "shared").symlink_to(ROOT.parent / "shared")
    return clone


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dry-run", action="store_true", help="print how each block would run, run nothing")
    parser.add_argument("--keep", action="store_true", help="keep the temporary clones and print where they are")
    parser.add_argument("--timeout", type=float, default=3600.0, help="seconds for all pages (default 3600)")
    parser.add_argument("--worktree", action="store_true", help="copy the working tree instead of cloning HEAD")
    parser.add_argument("--only", nargs="+", metavar="PAGE", help="run only these pages (README.md, docs/...)")
    args = parser.parse_args()

    selected = pages()
    if args.only:
        wanted = {(ROOT / p).resolve() for p in args.only}
        selected = [p for p in selected if p.resolve() in wanted]
    scripts = []
    for page in selected:
        label = page.relative_to(ROOT).as_posix()
        script, plan = page_script(page.read_text(encoding="utf-8"), "readme" if label == "README.md" else label)
        print(f"== {label}\n" + "\n".join(plan))
        if any(line.startswith("run ") for line in plan):  # a page whose every block is skipped needs no clone
            scripts.append((label, script))
    if args.dry_run:
        return 0
    tmp = Path(tempfile.mkdtemp(prefix="genie-readme-"))
    env = dict(os.environ)
    # The interpreter running this script is the environment the commands use, as an activated venv would be.
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    t0 = time.perf_counter()
    failed, times = [], []
    for index, (label, script) in enumerate(scripts):
        clone = _fresh_clone(tmp / f"{index:02d}", args.worktree)
        (clone / "readme-commands.sh").write_text(script, encoding="utf-8")
        page_env = dict(
            env, PYTHONPATH=os.pathsep.join(filter(None, [str(clone / "src"), os.environ.get("PYTHONPATH")]))
        )
        left = args.timeout - (time.perf_counter() - t0)
        start = time.perf_counter()
        try:
            code = subprocess.run(
                ["bash", "readme-commands.sh"], cwd=clone, env=page_env, timeout=max(left, 1)
            ).returncode
        except subprocess.TimeoutExpired:
            print(f"{label}: timed out after {args.timeout:.0f} s in all", file=sys.stderr)
            code = 124
        times.append(f"{label}: exit {code}, {time.perf_counter() - start:.0f} s")
        if code != 0:
            failed.append(label)
        if code == 124:
            break
    print("\n".join(times))
    print(
        f"README and docs blocks: {len(failed)} page(s) failed {failed} after {time.perf_counter() - t0:.0f} s in {tmp}"
    )
    if not args.keep:
        subprocess.run(["rm", "-rf", str(tmp)], check=False)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
