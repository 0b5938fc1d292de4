"""Timing summaries shared by the editor-latency scenarios (``bench/editor_latency.py``).

:func:`summary` sums up the per-move seconds of in-process runs (milliseconds, with how many moves evaluated
the network); :func:`spread` gives the median, 90th percentile and largest of any list of times or sizes.
"""

from __future__ import annotations

import statistics
from typing import Any

import numpy as np


def summary(seconds: list[float], networked: list[bool]) -> dict[str, Any]:
    """Return the median, p90 and largest of ``seconds`` in ms, the move count and the moves that ``networked``."""
    ms = sorted(1000 * s for s in seconds)
    return {
        "median_ms": statistics.median(ms),
        "p90_ms": float(np.percentile(ms, 90)),
        "max_ms": ms[-1],
        "moves": len(ms),
        "network_moves": int(sum(networked)),
    }


def spread(values: list[float]) -> dict[str, float]:
    """Return the median, 90th percentile, largest and count of ``values``."""
    a = np.asarray(values, dtype=np.float64)
    return {"median": float(np.median(a)), "p90": float(np.percentile(a, 90)), "max": float(a.max()), "n": len(a)}
