"""Input paths that must name regular files: a FIFO, a device or a folder is refused before it is opened.

Opening a FIFO blocks until some other process writes to it, and a character device such as ``/dev/zero``
never ends, so every reader of a user-given path goes through :func:`require_regular_file` first: it stats
the path (following links) and refuses anything but a regular file with one line that names the path and
what it is (``mesh file scan.obj is a FIFO, not a regular file``). :func:`open_regular_file` opens without
blocking and checks the opened file itself, so a path swapped for a FIFO after the check is refused too.
"""

from __future__ import annotations

import io
import os
import stat
from pathlib import Path
from typing import BinaryIO

from genie_inr.errors import GenieInputError

_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def file_kind(mode: int) -> str:
    """Return what a ``st_mode`` describes, as a phrase: ``"a regular file"``, ``"a FIFO"``, ``"a directory"``...

    Examples
    --------
    >>> import stat
    >>> file_kind(stat.S_IFIFO | 0o644)
    'a FIFO'
    """
    if stat.S_ISREG(mode):
        return "a regular file"
    return next((kind for test, kind in _KINDS if test(mode)), "a special file")


def _refusal(path: Path, what: str, mode: int) -> GenieInputError:
    return GenieInputError(f"{what} {path} is {file_kind(mode)}, not a regular file")


def require_regular_file(path: str | os.PathLike[str], what: str = "input file", folder_ok: bool = False) -> Path:
    """Return ``path`` as a Path if it names a regular file (after following links); refuse anything else.

    Parameters
    ----------
    path : the user-given path.
    what : what the file is, for the message (``"mesh file"``, ``"--points"``).
    folder_ok : accept a directory too (an option that takes a file or a folder of files).

    Raises
    ------
    GenieInputError
        If nothing is there (``"{what} not found: {path}"``), the path cannot be examined, or it is a FIFO,
        a device, a socket or (unless ``folder_ok``) a directory (``"{what} {path} is a FIFO, not a regular
        file"``). Nothing is opened, so a FIFO never blocks.
    """
    p = Path(path)
    try:
        mode = os.stat(p).st_mode
    except (FileNotFoundError, NotADirectoryError):
        raise GenieInputError(f"{what} not found: {p}") from None
    except (OSError, ValueError) as exc:  # a loop of links, a name too long, a NUL byte in the name
        raise GenieInputError(f"cannot read {what} {p}: {getattr(exc, 'strerror', None) or exc}") from None
    if not (stat.S_ISREG(mode) or (folder_ok and stat.S_ISDIR(mode))):
        raise _refusal(p, what, mode)
    return p


def open_regular_file(path: str | os.PathLike[str], what: str = "input file") -> BinaryIO:
    """Open a regular file for reading in binary, refusing anything else without blocking on it.

    The path is checked by :func:`require_regular_file`, opened with ``O_NONBLOCK`` (opening a FIFO
    then returns at once instead of waiting for a writer) and the opened file checked again with
    ``fstat``, so a FIFO or device put in its place between the two is refused, never read.

    Raises
    ------
    GenieInputError
        As :func:`require_regular_file`, and when the file cannot be opened (no permission).
    """
    p = require_regular_file(path, what)
    try:
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise GenieInputError(f"cannot read {what} {p}: {exc.strerror or exc}") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            raise _refusal(p, what, mode)
        os.set_blocking(fd, True)
        raw = io.FileIO(fd, "rb")
        raw.name = str(p)  # not the descriptor: readers (trimesh) name what they read after it
        return io.BufferedReader(raw)
    except BaseException:
        os.close(fd)
        raise
