"""Pause points: where a test stops a running command, to signal it at a known moment instead of racing it.

Inert unless the environment variable :data:`PAUSE_VARIABLE` (``GENIE_INR_PAUSE_AT``) names a point. A process
started with ``GENIE_INR_PAUSE_AT=render``, on reaching ``pause_point("render")``, writes the line
``genie-inr: paused at render`` to stderr and reads its standard input to the end. The test waits for that line,
sends its signal, then closes the process's standard input; the process goes on from the point with the signal
already delivered: a handler that raises (``KeyboardInterrupt``) raises in the read, one that only records
(:func:`~genie_inr.signal_hold.signals_held`) lets the read finish at end of input.

Points: ``render`` (:func:`~genie_inr.render.render_meshes`, inside :func:`~genie_inr.signal_hold.signals_held`,
its temporary picture created, before VTK draws); ``output-folder`` (:func:`~genie_inr.io.staged_output_folder`,
every file of the run written into the temporary folder, none moved onto ``--out`` yet).
"""

from __future__ import annotations

import os
import sys

#: The environment variable that names the point to pause at.
PAUSE_VARIABLE = "GENIE_INR_PAUSE_AT"


def paused_line(name: str) -> str:
    """Return the stderr line (without its newline) that says the process waits at point ``name``."""
    return f"genie-inr: paused at {name}"


def pause_point(name: str) -> None:
    """Wait here, when :data:`PAUSE_VARIABLE` is ``name``, until standard input ends; otherwise return at once."""
    if os.environ.get(PAUSE_VARIABLE) != name:
        return
    sys.stderr.write(paused_line(name) + "\n")
    sys.stderr.flush()
    while os.read(0, 4096):  # a signal handler that raises interrupts this read; one that returns resumes it
        pass
