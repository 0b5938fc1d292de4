"""The options several commands share, one dataclass each: a command's config derives from the ones it takes.

Each field's docstring is the option's ``--help`` and its default the option's default (``genie_inr.cli.arguments``
reads both; ``{mesh.HALVINGS}`` in a docstring is that value of ``genie_inr.mesh.defaults``). A command whose
option means something narrower declares the field again with its own docstring.
"""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.lift.defaults import DEFAULT_DEGREE
from genie_inr.mesh.defaults import DEFAULT_MEMORY_BUDGET

#: The frames coordinates are given or written in: the shape's original one, or the normalized [-1, 1]^3.
FRAMES = ("original", "normalized")
#: The axes a picture may draw pointing up.
AXES = ("x", "y", "z")


@dataclass(frozen=True, kw_only=True)
class ModelOption:
    """The model a command reads."""

    model: str
    """genie-inr checkpoint (.safetensors), or a bundled model's name: bunny, double-torus."""


@dataclass(frozen=True, kw_only=True)
class HeadOption:
    """The head a command reads or edits."""

    head: int = 0
    """Head to read."""


@dataclass(frozen=True, kw_only=True)
class DeviceOption:
    """Where the networks run."""

    device: str = "auto"
    """Torch device the networks train, run and are timed on: auto (cuda if available, else cpu), cpu, cuda, cuda:N
    or mps."""


@dataclass(frozen=True, kw_only=True)
class SeedOption:
    """The seed of every random draw."""

    seed: int = 0
    """Seed of every random draw (sample points, initializations, batches, targets)."""


@dataclass(frozen=True, kw_only=True)
class JsonOption:
    """The numbers of a command as JSON."""

    json: str | None = None
    """Also write the numbers (measurements and settings) as JSON to PATH."""


@dataclass(frozen=True, kw_only=True)
class OutputOption:
    """The one file a command writes."""

    output: str
    """File to write."""


@dataclass(frozen=True, kw_only=True)
class OutFolderOption:
    """The folder a command writes into; each command names its default."""

    out: str | None = None
    """Output folder."""


@dataclass(frozen=True, kw_only=True)
class MemoryBudgetOption:
    """The band features a mesher may cache."""

    memory_budget: float = DEFAULT_MEMORY_BUDGET / 1024**3
    """Most GiB of cached band features."""


@dataclass(frozen=True, kw_only=True)
class UpOption:
    """How a picture is turned."""

    up: str = "y"
    """Axis drawn pointing up."""


@dataclass(frozen=True, kw_only=True)
class LiftOptions:
    """Lifting the model onto B-splines before it is edited."""

    lift: int | None = None
    """Lift the model onto M^3 B-splines first (as genie-inr lift; degree + 1 <= M <= {lift.MAX_FUNCTIONS_PER_AXIS})
    and edit the lifted model: local drags, a wider span (a lifted MODEL is edited lifted without this flag)."""
    lift_degree: int = DEFAULT_DEGREE
    """B-spline degree of --lift."""


@dataclass(frozen=True, kw_only=True)
class ScaleOption:
    """A study's size, among its named scales; each study says what its scales are."""

    scale: str = "quick"
    """The study's size: test (seconds), quick (minutes on 2 CPU cores) or paper (a GPU)."""


@dataclass(frozen=True, kw_only=True)
class GlobalOptions:
    """The options of ``genie-inr`` itself, which every command takes too."""

    verbose: bool = False
    """Log progress details."""
    threads: int | None = None
    """Torch intra-op threads."""
