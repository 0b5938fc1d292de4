"""The CLI only parses: its command modules define parsers, runs and small helpers named for their role.

Library rules (a target, a formula, a memory estimate, a solve) live in the library, where the Python API
gets them too. A command module may define only:

- ``add_parser`` / ``add_arguments`` and ``add_*`` pieces of a parser;
- ``run`` and ``run_*``, the parts of one run for one kind of input (a lifted edit, a point-cloud edit);
- ``parse_*`` and ``check_*``: reading the command line and its input files, and refusing them, before work;
- ``*_help``, ``*_line(s)``, ``print_*`` and ``format_*``: text for the help and the output.

The CLI's own machinery (argument types, declared paths, exit codes, signals, stdout, torchrun, memory
refusals) sits in the modules of :data:`PLUMBING`, each with the reason it belongs to the CLI.
"""

import ast
import re
from pathlib import Path

import genie_inr.cli

CLI = Path(genie_inr.cli.__file__).parent

ROLES = re.compile(
    r"^(add_parser|add_arguments|add_\w+|run|run_\w+|parse_\w+|check_\w+|\w+_help|\w+_lines?|print_\w+|format_\w+)$"
)

PLUMBING = {
    "arguments.py": "shared parser pieces, and help and defaults read from the config dataclasses",
    "validation.py": "argparse types: every numeric option's range",
    "command_paths.py": "each command's declared input and output paths, checked before it runs",
    "messages.py": "one-line errors and exit codes",
    "main.py": "the entry point: the parser, the thread policy, the error and signal handling around run",
    "termination.py": "SIGTERM as an interrupt, and waiting for a stop signal",
    "standard_output.py": "stdout that may close (a pipe) or fill (a disk)",
    "process_group.py": "torchrun: joining the group and rank 0's output folder",
    "memory_estimate.py": "refusing up front a request that cannot fit in memory",
}


def _functions(path: Path) -> list[str]:
    return [n.name for n in ast.parse(path.read_text()).body if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef)]


def test_command_modules_define_only_parsers_runs_and_role_named_helpers():
    strays = {
        path.name: [name for name in _functions(path) if not ROLES.match(name)]
        for path in sorted(CLI.glob("*.py"))
        if path.name not in PLUMBING and path.name != "__init__.py"
    }
    assert {name: funcs for name, funcs in strays.items() if funcs} == {}


def test_every_plumbing_module_exists_and_every_command_module_has_a_run():
    assert all((CLI / name).is_file() for name in PLUMBING)
    studies = [p for p in CLI.glob("study_*.py") if p.name != "study_command.py"]  # study_command only groups them
    commands = [p for p in CLI.glob("*_command.py") if p.name != "study_command.py"] + studies
    assert len(commands) >= 20
    for path in commands:
        names = _functions(path)
        assert "run" in names and ("add_parser" in names or "add_arguments" in names), path.name
