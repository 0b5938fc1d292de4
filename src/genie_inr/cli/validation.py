"""Every numeric option's range, as argparse types, in one table.

The types (:func:`int_in_range`, :func:`positive_int`, :func:`finite_float`, :func:`positive_float`,
:func:`probability`, ...) refuse a value out of range while the command line is parsed, so a bad
number is an exit-2 one-liner before any file is read. :data:`OPTION_RANGES` says which type each
numeric option of each subcommand gets; :func:`apply_option_ranges` installs them on the parser
(options still typed plain ``int``/``float`` get :func:`any_int`/:func:`finite_float`, and
``tests/cli/test_option_ranges.py`` fails for any numeric option missing from the table).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable

from genie_inr.lift.defaults import DEGREES, MAX_FUNCTIONS_PER_AXIS
from genie_inr.mesh import MIN_RESOLUTION
from genie_inr.render import MAX_PANEL_SIZE, MIN_PANEL_SIZE

#: Largest sample count, grid resolution, step count... accepted anywhere: beyond it no request fits a machine.
MAX_COUNT = 10**9
MAX_SEED = 2**32 - 1
#: Largest --n of a Gram accumulated chunk by chunk (modes, space, explore), whose memory does not grow with N
#: but whose time does: the Gram's Monte-Carlo error is already ~1/sqrt(N) = 1e-4 at 10^8 points, and ten times
#: the points cost ten times the time for a third of the error.
MAX_GRAM_SAMPLES = 10**8
MAX_RESOLUTION = 4096

ArgType = Callable[[str], object]


def _named(fn: Callable[[str], object], name: str) -> ArgType:
    fn.__name__ = name  # argparse names the type in some messages
    return fn


def _short(text: str) -> str:
    return text if len(text) <= 40 else text[:37] + "..."


def int_in_range(low: int, high: int) -> ArgType:
    """Return an argparse type: an integer (no fraction, no exponent) in [low, high]."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got '{_short(text)}'") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"must be in {low}..{high}, got {_short(str(value))}")
        return value

    return _named(parse, f"int in {low}..{high}")


def positive_int(high: int = MAX_COUNT) -> ArgType:
    """Return an argparse type: an integer in 1..high."""
    return int_in_range(1, high)


def nonnegative_int(high: int = MAX_COUNT) -> ArgType:
    """Return an argparse type: an integer in 0..high."""
    return int_in_range(0, high)


def float_in_range(
    low: float = -math.inf, high: float = math.inf, low_open: bool = False, high_open: bool = False
) -> ArgType:
    """Return an argparse type: a finite float in [low, high] (open at an end when asked)."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got '{_short(text)}'") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be a finite number, got {text}")
        if value < low or value > high or (low_open and value == low) or (high_open and value == high):
            raise argparse.ArgumentTypeError(f"must be {_interval(low, high, low_open, high_open)}, got {value:g}")
        return value

    return _named(parse, "number")


def _interval(low: float, high: float, low_open: bool, high_open: bool) -> str:
    if high == math.inf:
        if low == 0.0:
            return "positive" if low_open else "zero or positive"
        return f"{'above' if low_open else 'at least'} {low:g}"
    if low == -math.inf:
        return f"{'below' if high_open else 'at most'} {high:g}"
    return f"in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"


def finite_float(text: str) -> float:
    """argparse type: any finite float."""
    return float_in_range()(text)  # type: ignore[return-value]


def positive_float(high: float = math.inf) -> ArgType:
    """Return an argparse type: a finite float in (0, high]."""
    return float_in_range(0.0, high, low_open=True)


def nonnegative_float(high: float = math.inf) -> ArgType:
    """Return an argparse type: a finite float in [0, high]."""
    return float_in_range(0.0, high)


probability = float_in_range(0.0, 1.0)
"""argparse type: a float in [0, 1]."""

any_int = int_in_range(-(2**63), 2**63 - 1)
"""argparse type: any integer that fits 64 bits (the fallback for an option missing from the table)."""

seed = int_in_range(0, MAX_SEED)
"""argparse type: a random seed, 0..2^32-1."""

resolution = int_in_range(MIN_RESOLUTION, MAX_RESOLUTION)
"""argparse type: grid nodes per axis."""

#: Largest magnitude of a brush length or coordinate on the command line, in any frame: its cube (the
#: Kelvinlets' eps^3) stays finite in float64. The bounds that matter, relative to the shape in the normalized
#: frame, are checked once the mesh or checkpoint is read (:func:`genie_inr.deform.check_brush_scale`).
MAX_BRUSH_MAGNITUDE = 1e100

#: The brush flags shared by ``deform`` and ``edit --brush`` (``--center``, ``--move``, ``--axis`` and ``--hinge``
#: are vectors: :func:`genie_inr.cli.brush_options.parse_vector3`, each coordinate within MAX_BRUSH_MAGNITUDE).
BRUSH_RANGES: dict[str, ArgType] = {
    "radius": positive_float(MAX_BRUSH_MAGNITUDE),
    "angle": float_in_range(-36000.0, 36000.0),
    "factor": positive_float(1e6),
    "falloff": positive_float(MAX_BRUSH_MAGNITUDE),
    "poisson_ratio": float_in_range(-1.0, 0.5, low_open=True),
}

#: Option ranges: ``"*"`` applies to every subcommand; a subcommand path ("edit", "study modes") overrides it.
OPTION_RANGES: dict[str, dict[str, ArgType]] = {
    "*": {
        "seed": seed,
        "head": nonnegative_int(10**6),
        "n": positive_int(),
        "samples": positive_int(),
        "resolution": resolution,
        "amplitude": finite_float,
        "memory_budget": positive_float(1 << 20),
        "steps": positive_int(10**8),
        "metric_samples": positive_int(),
        "num_modes": positive_int(10**6),
        "edit_samples": positive_int(),
        "cells": int_in_range(min(DEGREES) + 1, MAX_FUNCTIONS_PER_AXIS),
        "lift": int_in_range(min(DEGREES) + 1, MAX_FUNCTIONS_PER_AXIS),
        "degree": int_in_range(min(DEGREES), max(DEGREES)),
        "lift_degree": int_in_range(min(DEGREES), max(DEGREES)),
    },
    "fit": {
        "frequencies": nonnegative_int(32),
        "latent_dim": nonnegative_int(65536),
        "num_heads": positive_int(1024),
        "amplitude": positive_float(10.0),
        "batch_size": positive_int(),
        "lr": positive_float(10.0),
        "eikonal": nonnegative_float(1e6),
    },
    "render": {"size": int_in_range(MIN_PANEL_SIZE, MAX_PANEL_SIZE)},
    "modes": {"n": positive_int(MAX_GRAM_SAMPLES)},
    "space": {"n": positive_int(MAX_GRAM_SAMPLES)},
    "edit": {
        **BRUSH_RANGES,
        "ridge": nonnegative_float(1e6),
        "keep_beyond": positive_float(),
        "keep_weight": positive_float(1e12),
        "far_distance": positive_float(),
        "tolerance": positive_float(1.0),
        "normal_offset": positive_float(1.0),
        "smoothness": nonnegative_float(1e6),
    },
    "deform": {**BRUSH_RANGES, "steps": int_in_range(2, 10_000)},
    "explore": {"samples": positive_int(10_000), "sigma": positive_float(10.0), "n": positive_int(MAX_GRAM_SAMPLES)},
    "study modes": {"amplitude": positive_float(10.0)},
    "study in-span": {
        "edits": positive_int(1000),
        "modes_per_edit": positive_int(1000),
        "max_mode": positive_int(10**6),
    },
    "study compare": {
        "fit_steps": positive_int(10**8),
        "surface_points": positive_int(),
        "metric_samples": positive_int(),
    },
    "view": {"port": int_in_range(0, 65535), "num_modes": positive_int(10**4)},
}


def option_range(command: str, dest: str) -> ArgType | None:
    """Return the type that option ``dest`` of subcommand ``command`` gets, or None if the table has none."""
    return OPTION_RANGES.get(command, {}).get(dest) or OPTION_RANGES["*"].get(dest)


def numeric_actions(parser: argparse.ArgumentParser, prefix: str = "") -> list[tuple[str, argparse.Action]]:
    """Return (subcommand path, action) for every option of every subcommand whose type is numeric or ranged."""
    found: list[tuple[str, argparse.Action]] = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                found += numeric_actions(sub, f"{prefix} {name}".strip())
        elif action.type in (int, float) or (action.type is not None and option_range(prefix, action.dest)):
            found.append((prefix, action))
    return found


def apply_option_ranges(parser: argparse.ArgumentParser) -> None:
    """Give every numeric option of every subcommand its range from :data:`OPTION_RANGES`."""
    for command, action in numeric_actions(parser):
        ranged = option_range(command, action.dest)
        if ranged is None:
            ranged = any_int if action.type is int else finite_float
        action.type = ranged
        action.genie_ranged = True  # type: ignore[attr-defined]


def missing_option_ranges(parser: argparse.ArgumentParser) -> list[str]:
    """Return 'command --dest' for each plain int/float option that the table does not cover."""
    return [
        f"{command} {action.dest}"
        for command, action in numeric_actions(parser)
        if action.type in (int, float) and option_range(command, action.dest) is None
    ]


def parse_index_list(text: str, option: str, high: int = MAX_COUNT) -> list[int]:
    """Parse ``"0,1,2"`` into distinct non-negative integers, or raise GenieInputError naming ``option``."""
    from genie_inr.errors import GenieInputError

    items = [t.strip() for t in text.split(",")]
    try:
        values = [int(t) for t in items]
    except ValueError:
        raise GenieInputError(f"{option} must be comma-separated integers, got '{_short(text)}'") from None
    if not values or any(not 0 <= v <= high for v in values):
        raise GenieInputError(f"{option} entries must lie in 0..{high}, got '{_short(text)}'")
    return values
