"""Output folders written whole: a run writes into a temporary folder, moved onto ``--out`` only at its end.

:func:`staged_output_folder` yields a :class:`StagedFolder`, whose :attr:`~StagedFolder.path` the command
writes into. When the block ends normally, the files move onto the target folder:

- a target that does not exist yet is created by renaming the temporary folder (a hidden sibling
  ``.NAME.*.tmp``) onto it, so it appears complete or not at all;
- into an existing target (the temporary folder is then a hidden folder inside it), each new file
  replaces the file of the same name and every other file there is kept; nothing in the target
  changes before the run has finished, and the moves (renames on one file system) run with the
  interrupting signals held back.

When the block raises (a bad input, a failed write, Ctrl-C or SIGTERM), the temporary folder is removed
and the target is left as it was: no partial folder, no new file in an existing one, except what the run
published on purpose with :meth:`StagedFolder.publish` (a long study's consistent partial report). Before any file
moves, every target name is checked: none may be an input file of the running command
(:func:`~genie_inr.io.protect_inputs`), and a file may not replace a folder or a folder a file.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from genie_inr.errors import GenieInputError
from genie_inr.io.atomic_file import check_output_folder
from genie_inr.io.output_paths import check_not_protected
from genie_inr.pause_point import pause_point
from genie_inr.signal_hold import signals_held


@dataclass(frozen=True)
class StagedFolder:
    """Where a run writes (:attr:`path`) and where its files end up (:attr:`target`)."""

    path: Path
    """The temporary folder the run writes into."""
    target: Path
    """The output folder the files move to when the run ends."""

    def final(self, path: str | os.PathLike[str]) -> Path:
        """Return where ``path`` (a file under :attr:`path`) will be once the folder is committed."""
        return self.target / Path(path).relative_to(self.path)

    def publish(self) -> None:
        """Move the files written so far onto :attr:`target` now (creating it); later files stay staged.

        For long studies that keep what they finished: call it when the files written form a consistent
        set (the report, its data and its figures for the part done), so an interruption leaves that set.
        """
        if self.path == self.target:  # a throwaway folder (see genie_inr.cli.process_group)
            return
        try:
            self.target.mkdir(exist_ok=True)
        except OSError as exc:
            raise GenieInputError(f"cannot create the output folder {self.target}: {exc.strerror or exc}") from exc
        _commit(self.path, self.target, new=False)


def _default_folder_mode() -> int:
    # mkdtemp creates folders for the owner only; output folders get the usual umask mode.
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o777 & ~mask


def _planned_moves(source: Path, target: Path) -> list[tuple[Path, Path]]:
    """Return the renames that put the entries of ``source`` into the existing folder ``target``; refuse conflicts."""
    moves: list[tuple[Path, Path]] = []
    for entry in sorted(source.iterdir()):
        destination = target / entry.name
        if entry.is_dir() and not entry.is_symlink():
            if destination.is_dir() and not destination.is_symlink():
                moves += _planned_moves(entry, destination)
                continue
            if destination.exists() or destination.is_symlink():
                raise GenieInputError(f"cannot write the folder {destination}: a file of that name is there")
        else:
            if destination.is_dir() and not destination.is_symlink():
                raise GenieInputError(f"cannot write {destination}: a folder of that name is there")
            check_not_protected(destination)
        moves.append((entry, destination))
    return moves


def _commit(staging: Path, target: Path, new: bool) -> None:
    with signals_held():
        if new:
            try:
                os.rename(staging, target)
                return
            except OSError:  # the target appeared meanwhile: merge into it as into any existing folder
                pass
        try:
            for source, destination in _planned_moves(staging, target):
                os.replace(source, destination)
        except OSError as exc:
            raise GenieInputError(f"cannot write into {target}: {exc.strerror or exc}") from exc


@contextlib.contextmanager
def staged_output_folder(target: str | os.PathLike[str]) -> Iterator[StagedFolder]:
    """Yield a temporary folder to write into; move its files onto ``target`` when the block ends normally.

    If the block raises, the temporary folder is removed and ``target`` is left untouched (see the module
    docstring for the rule when ``target`` already holds files).

    Raises
    ------
    GenieInputError
        If ``target`` is a file, lies under /proc, /sys or /dev, or its parent does not exist (before the
        block runs); or, at the end, if a new file would replace an input of the command or a folder.
    """
    folder = check_output_folder(target)
    new = not folder.exists()
    where = folder.parent if new else folder
    try:
        staging = Path(tempfile.mkdtemp(prefix=f".{folder.name or 'out'}.", suffix=".tmp", dir=where))
    except OSError as exc:
        raise GenieInputError(f"cannot create the output folder {folder}: {exc.strerror or exc}") from exc
    try:
        os.chmod(staging, _default_folder_mode())
        yield StagedFolder(staging, folder)
        pause_point("output-folder")  # every file written, none moved: where tests interrupt (genie_inr.pause_point)
        _commit(staging, folder, new)
    finally:
        if staging.exists():
            shutil.rmtree(staging, ignore_errors=True)
