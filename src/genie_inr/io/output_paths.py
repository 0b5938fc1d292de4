"""Outputs kept apart from inputs: no output may be, or overwrite, an input file or another output.

A command names its input files and its outputs (files and folders); :func:`check_outputs_apart`
refuses, before any work, an output that resolves to (or is a hard link of) an input or another
output, and an output with the wrong suffix. As a last line of defence, :func:`protect_inputs`
registers the input files of the running command, and every atomic write refuses to replace one
of them (an output folder's own files, whose names are not known up front, are caught there).

:func:`check_output_name` refuses, also before any work, a name the file system cannot hold: longer
than its ``NAME_MAX`` once the atomic write's temporary sibling ``.NAME.XXXXXXXX.tmp[SUFFIX]`` is
made of it, or a path longer than ``PATH_MAX``. :func:`write_refusal` turns the operating system's
refusals while writing (no space, read-only, no permission, name too long) into one-line input errors.
"""

from __future__ import annotations

import errno
import os
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from genie_inr.errors import GenieInputError

#: Pseudo file systems that are never outputs: writes there talk to the kernel, not to a file.
SYSTEM_FOLDERS = (Path("/proc"), Path("/sys"), Path("/dev"))
#: Bytes the temporary sibling of an atomic write adds to an output's name: ``.`` + NAME + ``.XXXXXXXX.tmp``
#: (mkstemp's and mkdtemp's 8 random characters); a file's temporary name repeats its suffix as well.
TEMPORARY_NAME_EXTRA = len(".") + len(".XXXXXXXX.tmp")
#: The operating system's refusals to write a file that are the user's to fix, not bugs.
WRITE_ERRNOS = frozenset(
    {errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS, errno.EACCES, errno.EPERM, errno.ENAMETOOLONG}
)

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


def _path_limit(folder: Path, name: str, default: int) -> int:
    try:
        return int(os.pathconf(folder if str(folder) else ".", name))
    except (OSError, ValueError):  # the folder is missing (reported later), or the limit is not known
        return default


def check_output_name(path: str | os.PathLike[str], folder: bool = False) -> None:
    """Refuse an output (a file, or with ``folder`` an output folder) whose name the file system cannot hold.

    Each part of the path must fit ``NAME_MAX`` of the folder it is made in (``os.pathconf``, 255 bytes on
    most file systems), the last one with room for the temporary sibling of an atomic write
    (:data:`TEMPORARY_NAME_EXTRA` bytes, plus a file's suffix once more), and the whole path ``PATH_MAX``.
    The message says how long the name may be. Call it before any work.
    """
    out = Path(path)
    parent = out.parent
    name_max = _path_limit(parent, "PC_NAME_MAX", 255)
    for part in out.parent.parts:
        if len(os.fsencode(part)) > name_max:
            raise GenieInputError(
                f"output path {_short(str(out))}: the folder name {_short(part, 40)} is {len(os.fsencode(part))} "
                f"bytes long, more than the {name_max} a name may have"
            )
    length = len(os.fsencode(out.name))
    extra = TEMPORARY_NAME_EXTRA + (0 if folder else len(os.fsencode(out.suffix)))
    if length + extra > name_max:
        what = "output folder name" if folder else "output file name"
        raise GenieInputError(
            f"{what} {_short(out.name, 60)} is {length} bytes long: this file system allows {name_max} bytes per "
            f"name, and the atomic write's temporary name needs {extra} more, so use at most {name_max - extra}"
        )
    path_max = _path_limit(parent, "PC_PATH_MAX", 4096)
    if len(os.fsencode(str(out))) + extra >= path_max:
        raise GenieInputError(
            f"output path {_short(str(out))} is {len(os.fsencode(str(out)))} bytes long; this file system allows "
            f"paths of fewer than {path_max - extra} bytes here"
        )


def write_refusal(exc: OSError, path: str | os.PathLike[str]) -> GenieInputError | None:
    """Return the one-line input error for the operating system's refusal ``exc`` to write ``path``, or None.

    None means ``exc`` is not one of :data:`WRITE_ERRNOS` (no space, quota, file too large, read-only file
    system, no permission, name too long) and should propagate as it is.
    """
    if exc.errno not in WRITE_ERRNOS:
        return None
    return GenieInputError(f"cannot write {_short(str(path))}: {exc.strerror or os.strerror(exc.errno or 0)}")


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
        If an output has the wrong suffix or a name too long for the file system (:func:`check_output_name`),
        lies under /proc, /sys or /dev, is the same file as an input
        or as another output, or an output folder is an input file (the files an output folder receives
        are guarded when written, see :func:`protect_inputs`).
    """
    files = [Path(p) for p in inputs if p is not None and Path(p).is_file()]
    seen: list[tuple[str, Path]] = []
    for option, path, suffixes in outputs:
        out = Path(path)
        if suffixes and out.suffix.lower() not in suffixes:
            raise GenieInputError(f"{option} must end in {' or '.join(suffixes)}, got {_short(out.name)}")
        _named(option, check_output_name, out)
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
        _named(option, check_output_name, folder, True)
        check_not_system_path(folder)
        for f in files:
            if _same_file(folder, f):
                raise GenieInputError(f"{option} {_short(str(folder))} is the input file {_short(str(f))}")
        for other_option, other in seen:
            if _same_file(folder, other):
                raise GenieInputError(f"{option} and {other_option} name the same path {_short(str(folder))}")


def _named(option: str, check: Callable[..., None], *args: object) -> None:
    """Run ``check``; prefix the option's name to its refusal."""
    try:
        check(*args)
    except GenieInputError as exc:
        raise GenieInputError(f"{option}: {exc}") from None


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
