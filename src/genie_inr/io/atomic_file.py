"""Atomic output files: write to a temporary sibling, then rename over the target."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from genie_inr.errors import GenieInputError
from genie_inr.io.output_paths import check_not_protected, check_not_system_path, check_output_name, write_refusal
from genie_inr.io.output_transaction import stage_output


def _default_file_mode() -> int:
    # mkstemp creates files readable by the owner only; outputs get the usual umask mode.
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


def check_output_path(path: str | os.PathLike[str]) -> Path:
    """Return ``path`` as a Path after checking that its folder exists and is writable.

    Call this before any expensive work, so a bad output path fails at once.
    """
    out = Path(path)
    check_output_name(out)  # first: a name too long makes even stat fail (ENAMETOOLONG)
    check_not_system_path(out)
    folder = out.parent if str(out.parent) else Path(".")
    if not folder.is_dir():
        raise GenieInputError(f"output folder does not exist: {folder}")
    if not os.access(folder, os.W_OK):
        raise GenieInputError(f"output folder is not writable: {folder}")
    if out.is_dir():
        raise GenieInputError(f"output path is a folder, not a file: {out}")
    return out


def check_output_folder(path: str | os.PathLike[str]) -> Path:
    """Return ``path`` as a Path after checking that it can become an output folder: not a file, parent there.

    It is not created: call this before any expensive work, and create the folder once the inputs are checked.
    """
    folder = Path(path)
    check_output_name(folder, folder=True)
    check_not_system_path(folder)
    if folder.exists() and not folder.is_dir():
        raise GenieInputError(f"output path exists and is not a folder: {folder}")
    if not folder.parent.is_dir():
        raise GenieInputError(f"output folder's parent does not exist: {folder.parent}")
    return folder


@contextlib.contextmanager
def atomic_output_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; on success rename it onto ``path``.

    If the body raises, the temporary file is removed and ``path`` is left as it was. An input file of
    the running command (see :func:`~genie_inr.io.output_paths.protect_inputs`) is never replaced, and
    an operating-system refusal (no space, read-only file system), while the body writes the temporary
    file or while it is renamed, is reported as bad input (:func:`~genie_inr.io.output_paths.write_refusal`).
    The temporary name keeps the target's suffix so that writers that pick a format by
    extension (trimesh, matplotlib) still work. Inside :func:`~genie_inr.io.output_transaction`, the
    complete temporary file is staged instead, and renamed with the command's other outputs.
    """
    out = check_output_path(path)
    check_not_protected(out)
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{out.name}.", suffix=f".tmp{out.suffix}", dir=out.parent)
    except OSError as exc:
        raise GenieInputError(f"cannot write {out}: {exc.strerror or exc}") from exc
    os.close(fd)
    tmp = Path(tmp_name)
    staged = False
    try:
        try:
            yield tmp
        except OSError as exc:  # the writer's own write failed: no space, a read-only file system...
            refusal = write_refusal(exc, out)
            if refusal is None:
                raise
            raise refusal from exc
        try:
            with open(tmp, "rb+") as handle:
                os.fsync(handle.fileno())
            os.chmod(tmp, _default_file_mode())
            staged = stage_output(tmp, out)  # inside an output transaction, renamed when it commits
            if not staged:
                os.replace(tmp, out)
        except OSError as exc:
            raise GenieInputError(f"cannot write {out}: {exc.strerror or exc}") from exc
    finally:
        if not staged and tmp.exists():
            tmp.unlink()
