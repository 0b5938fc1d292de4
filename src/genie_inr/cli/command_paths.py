"""What each subcommand reads and writes, declared once, checked centrally before it runs.

A subcommand calls :func:`declare_paths` on its parser with the ``dest`` names of its input options,
of its output files (with the suffixes each accepts), of its output folders and of the inputs that
name a checkpoint. Before the command runs, :func:`checked_command_paths` refuses an input that is a
FIFO, a device or a socket (:func:`check_input_kinds`), an output that is an input or another output,
or has the wrong suffix (:func:`genie_inr.io.check_outputs_apart`), and a checkpoint that is not there
(:func:`check_checkpoints_exist`), all before torch is imported. While it runs, :func:`guarded_run`
protects the input files against any atomic write, and on failure removes the output folders it
created if they are still empty (on rank 0 only, under ``torchrun``: the other ranks write no outputs).
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from genie_inr.checkpoint import model_path
from genie_inr.io import check_outputs_apart, protect_inputs, require_regular_file

JSON_SUFFIXES = (".json",)


@dataclass(frozen=True)
class CommandPaths:
    """The ``dest`` names of a subcommand's inputs, output files (dest -> accepted suffixes) and output folders."""

    inputs: tuple[str, ...] = ()
    outputs: dict[str, tuple[str, ...]] = field(default_factory=dict)
    folders: tuple[str, ...] = ()
    labels: dict[str, str] = field(default_factory=dict)
    """How messages name each input: its long option (``--points``), or ``input`` for a positional argument."""
    checkpoints: tuple[str, ...] = ()
    """The inputs that name a genie-inr checkpoint: a file, or a bundled model's name."""


def declare_paths(
    parser: argparse.ArgumentParser,
    inputs: Sequence[str] = (),
    outputs: dict[str, tuple[str, ...]] | None = None,
    folders: Sequence[str] = (),
    checkpoints: Sequence[str] = (),
) -> None:
    """Record the subcommand's paths on its parser; ``json`` outputs always need the .json suffix.

    ``checkpoints`` are inputs (listed in ``inputs`` too) that name a checkpoint, which must exist.

    Call it after the options are added: a ``dest`` the parser does not have is a programming error
    (a renamed option), raised at once rather than leaving that path unchecked.
    """
    declared = dict(outputs or {})
    known = {action.dest for action in parser._actions}
    unknown = [d for d in (*inputs, *declared, *folders) if d not in known]
    if unknown:
        raise ValueError(f"declare_paths: {parser.prog} has no option with dest {', '.join(unknown)}")
    if not set(checkpoints) <= set(inputs):
        raise ValueError(f"declare_paths: {parser.prog} declares checkpoints that are not inputs")
    if "json" in declared and not declared["json"]:
        declared["json"] = JSON_SUFFIXES
    labels = {
        a.dest: max(a.option_strings, key=len) if a.option_strings else "input"
        for a in parser._actions
        if a.dest in inputs
    }
    parser.set_defaults(
        command_paths=CommandPaths(tuple(inputs), declared, tuple(folders), labels, checkpoints=tuple(checkpoints))
    )


def _option(dest: str) -> str:
    return {"output": "-o/--output", "out": "--out"}.get(dest, "--" + dest.replace("_", "-"))


def _values(args: argparse.Namespace, dest: str) -> list[str]:
    value = getattr(args, dest, None)
    if value is None:
        return []
    if isinstance(value, list | tuple):
        return [str(v) for v in value]
    return [str(value)]


def input_files(args: argparse.Namespace) -> list[Path]:
    """Return the existing input files the parsed command names (folders given as inputs: their files)."""
    paths = getattr(args, "command_paths", None) or CommandPaths()
    files: list[Path] = []
    for dest in paths.inputs:
        for value in _values(args, dest):
            if not value:  # "" is no path (and Path("") would be the working folder)
                continue
            p = Path(value)
            if p.is_file():
                files.append(p)
            elif p.is_dir():
                files += [f for f in sorted(p.iterdir())[:10_000] if f.is_file()]
    return files


def check_input_kinds(args: argparse.Namespace) -> None:
    """Refuse an input that exists but is neither a regular file nor a folder (a FIFO, ``/dev/zero``), unopened.

    Inputs that do not exist are left to the command (a shape or bundled model name, or a missing file it
    reports); folders too, since some inputs take a folder of files. The library's readers check again.
    """
    paths = getattr(args, "command_paths", None) or CommandPaths()
    for dest in paths.inputs:
        for value in _values(args, dest):
            if value and os.path.exists(value):  # stat only: a FIFO is never opened here
                require_regular_file(value, paths.labels.get(dest, "input"), folder_ok=True)


def check_checkpoints_exist(args: argparse.Namespace) -> None:
    """Refuse a checkpoint input that is not a regular file, with the message :func:`genie_inr.load_checkpoint`
    gives (a bundled model's name stands for its file)."""
    paths = getattr(args, "command_paths", None) or CommandPaths()
    for dest in paths.checkpoints:
        for value in _values(args, dest):
            require_regular_file(model_path(value), "checkpoint file")


def checked_command_paths(args: argparse.Namespace) -> None:
    """Refuse, before any work, special files as inputs, outputs that would overwrite an input or each
    other, or lack their suffix, and checkpoints that are not there."""
    paths = getattr(args, "command_paths", None)
    if paths is None:
        return
    check_input_kinds(args)
    outputs = [
        (_option(dest), value, suffixes) for dest, suffixes in paths.outputs.items() for value in _values(args, dest)
    ]
    folders = [(_option(dest), value) for dest in paths.folders for value in _values(args, dest)]
    check_outputs_apart(input_files(args), outputs, folders)
    check_checkpoints_exist(args)


@contextmanager
def _removing_new_empty_folders(folders: list[Path]) -> Iterator[None]:
    new = [f for f in folders if not f.exists()]
    try:
        yield
    except BaseException:
        for folder in new:
            _remove_if_empty(folder)
        raise


def _remove_if_empty(folder: Path) -> None:
    """Remove ``folder`` and its sub-folders when none of them holds a file."""
    if not folder.is_dir() or folder.is_symlink():
        return
    for child in folder.iterdir():
        if child.is_dir() and not child.is_symlink():
            _remove_if_empty(child)
    if not any(folder.iterdir()):
        folder.rmdir()


def guarded_run(args: argparse.Namespace, run: Callable[[argparse.Namespace], None]) -> None:
    """Run the command with its inputs protected; on failure, remove output folders it created and left empty."""
    from genie_inr.distributed import current_group

    paths = getattr(args, "command_paths", None) or CommandPaths()
    # Under torchrun only rank 0 writes the outputs: the other ranks leave its folders alone.
    main_rank = current_group().is_main
    folders = [Path(v) for dest in paths.folders for v in _values(args, dest)] if main_rank else []
    with protect_inputs(input_files(args)), _removing_new_empty_folders(folders):
        run(args)
