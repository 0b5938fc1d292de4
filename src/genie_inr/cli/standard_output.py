"""Standard output that cannot be written (``>/dev/full``, a closed pipe): one error line, no traceback.

The CLI prints its results last. When standard output is a full disk, ``/dev/full`` or a pipe whose
reader has gone, ``print`` (or the flush of Python's buffer) raises OSError: inside a command that was
``genie-inr: failed: OSError`` with exit 1, and at interpreter exit an ``Exception ignored`` message.
While a command runs, :func:`guarded_stdout` puts a thin wrapper in ``sys.stdout`` that turns such an
error into :class:`StandardOutputError` (not an OSError, so no writer of an output file mistakes it
for its own); :func:`genie_inr.cli.main.main` reports it as one line and exit 2, after
:func:`silence_stdout`, so that nothing is flushed into the broken stream again at exit.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator
from typing import Any, TextIO


class StandardOutputError(Exception):
    """Standard output could not be written; the message names it and the reason."""


def _stdout_name(stream: TextIO) -> str:
    try:
        return os.readlink(f"/proc/self/fd/{stream.fileno()}")
    except (AttributeError, OSError, ValueError):
        return ""


class _GuardedStream:
    """A text stream that forwards everything to ``stream`` and raises StandardOutputError when it fails."""

    def __init__(self, stream: TextIO) -> None:
        self._stream = stream

    def _failed(self, exc: OSError) -> StandardOutputError:
        name = _stdout_name(self._stream)
        where = f" ({name})" if name else ""
        return StandardOutputError(f"cannot write to standard output{where}: {exc.strerror or exc}")

    def write(self, text: str) -> int:
        try:
            return self._stream.write(text)
        except OSError as exc:
            raise self._failed(exc) from exc

    def writelines(self, lines: Any) -> None:
        for line in lines:
            self.write(line)

    def flush(self) -> None:
        try:
            self._stream.flush()
        except OSError as exc:
            raise self._failed(exc) from exc

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


@contextlib.contextmanager
def guarded_stdout() -> Iterator[None]:
    """While the block runs, a failed write to ``sys.stdout`` raises :class:`StandardOutputError`."""
    original = sys.stdout
    guard = _GuardedStream(original)
    sys.stdout = guard
    try:
        yield
    finally:
        if sys.stdout is guard:  # a rank other than 0 may have replaced it for good (process_group)
            sys.stdout = original


def silence_stdout() -> None:
    """Point standard output's file descriptor at the null device, so what is left in its buffer goes nowhere.

    Without this, Python flushes the buffer again at exit, fails again and prints ``Exception ignored``.
    """
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # not a real file (a StringIO under a test): nothing to do
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
    finally:
        os.close(devnull)
    with contextlib.suppress(OSError, ValueError):
        sys.stdout.flush()
