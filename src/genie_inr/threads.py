"""How many torch intra-op threads to run: from the cores that are free and the size of the work.

Torch starts one intra-op thread per core. When other jobs share the cores those threads thrash: each parallel
region waits for its slowest thread, and that thread is waiting for a core (see docs/benchmarks.md, section "Torch
threads: the CLI's thread policy"). The policy here counts the cores this
process may run on (``os.sched_getaffinity``), subtracts the cores the other jobs keep busy *now*, and never
gives a batch of work fewer than ``POINTS_PER_THREAD`` points per thread.

"Now" is measured, not averaged: the machine's busy CPU time (``/proc/stat``) minus this process's own
(``time.process_time``) over the window from importing this module to choosing (the CLI imports torch in
between, so the window costs nothing; it is stretched to ``MIN_WINDOW_SECONDS`` if shorter). The one-minute load
average, used where ``/proc/stat`` is missing, lags: a command started right after another one finished still
sees the first one's load and would run on too few threads on free cores.

The library never chooses torch's thread count by itself: importing it leaves the global state alone. The CLI
calls :func:`apply_thread_policy` once at start, and a user's own script may do the same. (Code that runs its
own pool of that many worker threads, :func:`genie_inr.gram.host_features`, sets the intra-op count to 1 for
the pool's duration: :func:`intra_op_threads`.)
"""

from __future__ import annotations

import logging
import math
import os
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

from genie_inr.errors import GenieInputError

logger = logging.getLogger(__name__)

THREADS_VARIABLE = "GENIE_INR_THREADS"
"""Environment variable that fixes the thread count, like ``--threads``."""

POINTS_PER_THREAD = 512
"""Fewest points per network batch worth another thread; smaller batches run on one thread.

Chosen with ``bench/fit_step_threads.py`` (docs/benchmarks.md, "Torch threads: the CLI's thread policy")."""

_LIBRARY_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS")

MIN_WINDOW_SECONDS = 0.2
"""Shortest window over which the other jobs' CPU use is measured."""

THREADS_PER_CORE = 4
"""Most threads per core that ``--threads`` or ``GENIE_INR_THREADS`` may ask for (see :func:`max_thread_count`)."""

MAX_THREADS = 1024
"""Most threads on any machine, however many cores it has."""


@dataclass(frozen=True)
class CpuSnapshot:
    """The machine's busy CPU seconds (all cores, ``/proc/stat``), this process's CPU seconds, and the wall clock."""

    machine_busy: float
    own: float
    wall: float


def cpu_snapshot() -> CpuSnapshot | None:
    """Return a :class:`CpuSnapshot` now, or None where ``/proc/stat`` cannot be read (not Linux)."""
    try:
        with open("/proc/stat", encoding="ascii") as stat:
            fields = stat.readline().split()
        ticks = [int(v) for v in fields[1:]]
        hz = os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, AttributeError):
        return None
    if fields[0] != "cpu" or len(ticks) < 4:
        return None
    idle = ticks[3] + (ticks[4] if len(ticks) > 4 else 0)  # idle + iowait
    busy = sum(ticks[:8]) - idle  # user nice system idle iowait irq softirq steal (guest is inside user)
    return CpuSnapshot(busy / hz, time.process_time(), time.monotonic())


_IMPORTED = cpu_snapshot()


@dataclass(frozen=True)
class ThreadChoice:
    """The intra-op thread count chosen, and why.

    Attributes
    ----------
    threads
        Number of torch intra-op threads (at least 1).
    reason
        One line saying where the number came from (an option, a variable, or the policy's inputs).
    """

    threads: int
    reason: str


def usable_cores() -> int:
    """Return the number of cores this process may run on (its CPU affinity, else ``os.cpu_count()``)."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not on Linux
        return os.cpu_count() or 1


def busy_cores(since: CpuSnapshot | None = None) -> tuple[float, str]:
    """Return (cores kept busy by other jobs, how it was measured).

    Other jobs' CPU seconds per wall second from ``since`` (default: when this module was imported) to now,
    the window stretched to :data:`MIN_WINDOW_SECONDS`; the one-minute load average where ``/proc/stat`` is
    missing; 0 where neither is known.
    """
    start = _IMPORTED if since is None else since
    if start is not None:
        wait = MIN_WINDOW_SECONDS - (time.monotonic() - start.wall)
        if wait > 0:
            time.sleep(wait)
        end = cpu_snapshot()
        if end is not None and end.wall > start.wall:
            window = end.wall - start.wall
            others = (end.machine_busy - start.machine_busy) - (end.own - start.own)
            return max(0.0, others / window), f"measured over {window:.2f} s"
    try:
        return os.getloadavg()[0], "the one-minute load average"
    except (AttributeError, OSError):  # not on Unix
        return 0.0, "unknown"


def policy_threads(cores: int, load: float, work_points: int | None = None) -> int:
    """Return the thread count for ``cores`` usable cores under ``load`` for batches of ``work_points`` points.

    Parameters
    ----------
    cores
        Cores this process may run on (at least 1).
    load
        Cores the other jobs keep busy (:func:`busy_cores`, measured before this process starts work).
    work_points
        Points in one batch of network evaluations, or None when the batches are large (meshing, features).

    Returns
    -------
    int
        ``round(cores - load)`` clamped to ``[1, cores]``, and at most ``work_points // POINTS_PER_THREAD``
        (but at least 1).

    Examples
    --------
    >>> policy_threads(2, 0.1), policy_threads(2, 4.8), policy_threads(2, 0.1, work_points=256)
    (2, 1, 1)
    """
    free = min(cores, max(1, math.floor(cores - load + 0.5)))
    if work_points is not None:
        free = min(free, max(1, work_points // POINTS_PER_THREAD))
    return free


def max_thread_count() -> int:
    """Return the most threads a count may ask for: :data:`THREADS_PER_CORE` per core, at most :data:`MAX_THREADS`.

    More threads than cores only thrash (each parallel region waits for its slowest thread), and each OpenMP
    thread reserves a stack: ``--threads 100000`` ended the process inside libgomp ("Out of memory", exit 1)
    and a count beyond 64 bits in torch ("Overflow"). Four per core (``os.cpu_count()``, all of the machine's,
    not only this process's affinity) leaves room to measure oversubscription.

    Examples
    --------
    >>> 4 <= max_thread_count() <= MAX_THREADS
    True
    """
    return max(1, min(MAX_THREADS, THREADS_PER_CORE * (os.cpu_count() or 1)))


def parse_thread_count(text: str, source: str) -> int:
    """Return ``text`` as a thread count in 1..:func:`max_thread_count`; ``source`` names where it came from."""
    shown = text if len(text) <= 40 else text[:37] + "..."
    try:
        value = int(text)
    except ValueError:
        raise GenieInputError(f"{source} must be a whole number of threads, got '{shown}'") from None
    if value < 1:
        raise GenieInputError(f"{source} must be at least 1, got {shown}")
    limit = max_thread_count()
    if value > limit:
        raise GenieInputError(
            f"{source} must be at most {limit} ({THREADS_PER_CORE} threads per core of the {os.cpu_count() or 1} "
            f"cores here, {MAX_THREADS} at most), got {shown}"
        )
    return value


def choose_threads(requested: int | None = None, work_points: int | None = None) -> ThreadChoice | None:
    """Return the thread count to use, or None where ``OMP_NUM_THREADS``/``MKL_NUM_THREADS`` already fix it.

    In order: ``requested`` (``--threads``), the ``GENIE_INR_THREADS`` variable, the user's own OpenMP/MKL
    variable (left as torch read it), and last :func:`policy_threads` on the free cores.
    """
    if requested is not None:
        return ThreadChoice(parse_thread_count(str(requested), "--threads"), "--threads")
    variable = os.environ.get(THREADS_VARIABLE, "").strip()
    if variable:
        return ThreadChoice(parse_thread_count(variable, THREADS_VARIABLE), THREADS_VARIABLE)
    for name in _LIBRARY_VARIABLES:
        if os.environ.get(name, "").strip():
            return None
    cores, (load, how) = usable_cores(), busy_cores()
    threads = policy_threads(cores, load, work_points)
    batch = f", batches of {work_points} points" if work_points is not None else ""
    return ThreadChoice(threads, f"{cores} usable cores, {load:.2f} busy with other jobs ({how}){batch}")


def apply_thread_policy(requested: int | None = None, work_points: int | None = None) -> int:
    """Set torch's intra-op thread count from :func:`choose_threads` and return the count in effect.

    Call it once, before any torch work: it changes process-wide state, which is why only the CLI (or a user's
    own script) calls it and importing genie_inr never does.
    """
    import torch

    choice = choose_threads(requested, work_points)
    if choice is not None:
        torch.set_num_threads(choice.threads)
        logger.info("torch threads: %d (%s)", choice.threads, choice.reason)
    else:
        logger.info("torch threads: %d (from OMP_NUM_THREADS/MKL_NUM_THREADS)", torch.get_num_threads())
    return torch.get_num_threads()


@contextmanager
def thread_policy(requested: int | None = None, work_points: int | None = None) -> Iterator[int]:
    """Apply :func:`apply_thread_policy` for the ``with`` block and yield the count; restore the old count after.

    The CLI's ``main`` runs each command inside it, so calling ``main`` in-process (tests, scripts) leaves the
    caller's thread count as it was.
    """
    import torch

    previous = torch.get_num_threads()
    try:
        yield apply_thread_policy(requested, work_points)
    finally:
        torch.set_num_threads(previous)


@contextmanager
def intra_op_threads(count: int) -> Iterator[None]:
    """Run the ``with`` block with torch's intra-op thread count at ``count``; restore the old count after.

    For library code that runs its own worker threads (each on one intra-op thread) for the block's duration.
    """
    import torch

    previous = torch.get_num_threads()
    if previous == count:
        yield
        return
    torch.set_num_threads(count)
    try:
        yield
    finally:
        torch.set_num_threads(previous)
