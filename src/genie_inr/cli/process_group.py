"""Joining a ``torchrun`` launch from the command line: which commands run distributed, and rank 0 alone speaks."""

from __future__ import annotations

import argparse
import contextlib
import os
import shutil
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

from genie_inr.cli.arguments import resolve_device
from genie_inr.errors import GenieInputError

if TYPE_CHECKING:
    from genie_inr.distributed import ProcessGroup
    from genie_inr.io import StagedFolder


def mark_distributed(parser: argparse.ArgumentParser) -> None:
    """Declare that a subcommand runs under ``torchrun`` (its Gram, features or training split over the ranks)."""
    parser.set_defaults(distributed=True)


def join_process_group(args: argparse.Namespace) -> ProcessGroup:
    """Join the ``torchrun`` process group when there is one; on ranks other than 0, silence stdout.

    A command not marked with :func:`mark_distributed` is refused under ``torchrun``: running W copies
    of it would do the same work W times and race on its outputs.
    """
    from genie_inr.distributed import ProcessGroup, environment_world_size, init_from_environment

    if environment_world_size() <= 1:
        return ProcessGroup()
    if not getattr(args, "distributed", False):
        raise GenieInputError(
            f"'genie-inr {args.command}' does not run under torchrun; run it as one process "
            "(distributed: fit, modes, edit, study stability, study modes, study in-span)"
        )
    group = init_from_environment(resolve_device(getattr(args, "device", None) or "cpu"))
    if not group.is_main:
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - for the life of the process
    return group


@contextlib.contextmanager
def study_output_folder(path: str) -> Iterator[StagedFolder]:
    """Yield the study's output folder: on rank 0 a staged one, moved onto ``path`` at the end; a throwaway elsewhere.

    On rank 0 the study writes into a temporary folder that becomes ``path`` only when the block ends
    normally (:func:`genie_inr.io.staged_output_folder`). Every rank runs the whole study (the Grams and
    features inside are shared out over the ranks), and the pictures and reports the other ranks would
    write go into a folder deleted afterwards, so only rank 0's reach ``path``.
    """
    from genie_inr.distributed import current_group
    from genie_inr.io import StagedFolder, staged_output_folder

    if current_group().is_main:
        with staged_output_folder(path) as folder:
            yield folder
        return
    scratch = Path(tempfile.mkdtemp(prefix="genie-inr-rank-"))
    try:
        yield StagedFolder(scratch, scratch)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
