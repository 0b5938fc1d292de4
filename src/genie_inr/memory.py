"""How much memory this process may still use, and byte counts written for people.

The one place that reads it: the CLI refuses requests that cannot fit
(:mod:`genie_inr.cli.memory_estimate`), and the loader of user arrays refuses a file whose arrays declare
more than fits (:mod:`genie_inr.io.user_arrays`) before it decompresses anything.
"""

from __future__ import annotations

import os
import resource


def available_memory_bytes() -> int:
    """Return the memory this process may still use: the lower of MemAvailable and the address-space limit."""
    limits = []
    try:
        with open("/proc/meminfo", encoding="ascii") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    limits.append(int(line.split()[1]) * 1024)
    except (OSError, ValueError, IndexError):
        pass
    if not limits:
        try:
            limits.append(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
        except (ValueError, OSError, AttributeError):
            limits.append(1 << 62)
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft != resource.RLIM_INFINITY:
        limits.append(soft)
    return min(limits)


def format_bytes(n: float) -> str:
    """Return ``n`` bytes as a short human figure (KB, MB, GB, TB, PB; powers of 1024).

    Examples
    --------
    >>> format_bytes(3 * 1024**3)
    '3 GB'
    """
    for unit in ("B", "KB", "MB", "GB", "TB", "PB"):
        if n < 1024 or unit == "PB":
            return f"{n:.3g} {unit}"
        n /= 1024
    return f"{n:.3g} PB"
