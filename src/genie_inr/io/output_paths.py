"""Outputs kept apart from inputs: no output may be, or overwrite, an input file or another output.

A command names its input files and its outputs (files and folders); :func:`check_outputs_apart`
refuses, before any work, an output that resolves to (or is a hard link of) an input or another
output, and an output with the wrong suffix. As a last line of defence, :func:`protect_inputs`
registers the input files of the running command, and every atomic write refuses to replace one
of them (an output folder's own files, whose names are not known up front, are caught there).
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from genie_inr.errors import GenieInputError

#: Pseudo file systems that are never outputs: writes there talk to the kernel, not to a file.
SYSTEM_FOLDERS = (Path("/proc"), Path("/sys"), Path("/dev"))

_protected: list[Path] = []


def _resolved(path: str | os.PathLike[str]) -> Path:
    return Path(os.path.abspath(path)).resolve(strict=False)


def _same_file(a: Path, b: Path) -> bool:
    """True when a and b are one file: the same resolved path, or (both existing) one inode (hard links)."""
    if _resolved(a) == _resolved(b):
        return True
    try:
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


def check_not_system_path(path: str | os.PathLike[str]) -> None:
    """Refuse an output under /proc, /sys or /dev (after resolving links)."""
    resolved = _resolved(path)
    for folder in SYSTEM_FOLDERS:
        if resolved == folder or folder in resolved.parents:
            raise GenieInputError(f"output {path} lies under {folder}, which holds no ordinary files")


def check_outputs_apart(
    inputs: Iterable[str | os.PathLike[str]],
    outputs: Sequence[tuple[str, str | os.PathLike[str], tuple[str, ...]]],
    folders: Sequence[tuple[str, str | os.PathLike[str]]] = (),
) -> None:
    """Refuse outputs that would destroy an input or each other, before any work.

    Parameters
    ----------
    inputs : paths read by the command; those that are not existing files (shape names) are skipped.
    outputs : (option, path, suffixes) per output file; ``suffixes`` (lower case, with the dot) are the
        accepted endings, empty for any.
    folders : (option, path) per output folder.

    Raises
    ------
    GenieInputError
        If an output has the wrong suffix, lies under /proc, /sys or /dev, is the same file as an input
        or as another output, or an output folder is an input file (the files an output folder receives
        are guarded when written, see :func:`protect_inputs`).
    """
    files = [Path(p) for p in inputs if p is not None and Path(p).is_file()]
    seen: list[tuple[str, Path]] = []
    for option, path, suffixes in outputs:
        out = Path(path)
        if suffixes and out.suffix.lower() not in suffixes:
            raise GenieInputError(f"{option} must end in {' or '.join(suffixes)}, got {_short(out.name)}")
        check_not_system_path(out)
        for f in files:
            if _same_file(out, f):
                raise GenieInputError(
                    f"{option} {_short(str(out))} is the input file {_short(str(f))}: refusing to overwrite it"
                )
        for other_option, other in seen:
            if _same_file(out, other):
                raise GenieInputError(f"{option} and {other_option} name the same file {_short(str(out))}")
        seen.append((option, out))
    for option, path in folders:
        folder = Path(path)
        check_not_system_path(folder)
        for f in files:
            if _same_file(folder, f):
                raise GenieInputError(f"{option} {_short(str(folder))} is the input file {_short(str(f))}")
        for other_option, other in seen:
            if _same_file(folder, other):
                raise GenieInputError(f"{option} and {other_option} name the same path {_short(str(folder))}")


def _short(text: str, limit: int = 120) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


@contextmanager
def protect_inputs(paths: Iterable[str | os.PathLike[str]]) -> Iterator[None]:
    """While the block runs, refuse any atomic write that would replace one of these existing files."""
    added = [Path(p) for p in paths if p is not None and Path(p).is_file()]
    _protected.extend(added)
    try:
        yield
    finally:
        for p in added:
            _protected.remove(p)


def check_not_protected(path: str | os.PathLike[str]) -> None:
    """Raise GenieInputError if ``path`` is one of the running command's input files."""
    for p in _protected:
        if _same_file(Path(path), p):
            raise GenieInputError(f"refusing to overwrite the input file {_short(str(p))} with an output")
