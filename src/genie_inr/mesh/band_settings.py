"""A narrow-band mesher's grid and band settings: one home for their defaults and their checks.

:class:`~genie_inr.mesh.NarrowBandMesher`, :class:`~genie_inr.mesh.lifted_band_mesher.LiftedBandMesher` and
:func:`~genie_inr.mesh.lifted_band_mesher.band_mesher` take ``resolution`` and then the keywords of
:class:`BandOptions`; each builds one :class:`BandSettings`, which fills in the defaults and refuses bad values.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TypedDict

from genie_inr.mesh.block_grid import check_band_settings
from genie_inr.mesh.block_marching import check_marching_cubes_method
from genie_inr.mesh.defaults import DEFAULT_MEMORY_BUDGET


class BandOptions(TypedDict, total=False):
    """The keywords a band mesher takes after ``resolution``; :class:`BandSettings` documents each."""

    bias: bool
    block: int
    lipschitz: float
    memory_budget: int
    marching_cubes: str


@dataclass(frozen=True)
class BandSettings:
    """A band mesher's grid and band, checked when made.

    Examples
    --------
    >>> BandSettings(64, block=8).block
    8
    >>> BandSettings(64, lipschitz=0.0)
    Traceback (most recent call last):
    ...
    genie_inr.errors.GenieInputError: lipschitz must be positive, got 0.0
    """

    resolution: int = 256
    """Grid nodes per axis over [-1, 1]^3, as for :func:`genie_inr.mesh.extract_mesh`."""
    bias: bool = True
    """Whether theta has the bias entry last or not."""
    block: int = 4
    """Cells per block edge: the coarse level has a node every ``block`` fine nodes."""
    lipschitz: float = 1.0
    """Assumed bound of |grad f|, for the coarse test (1 for an exact SDF; larger is safer and slower)."""
    memory_budget: int = DEFAULT_MEMORY_BUDGET
    """Bytes of cached node data allowed; blocks beyond it are evicted least recently used first, and if one mesh
    alone needs more, the excess is evaluated without caching."""
    marching_cubes: str = "lewiner"
    """``"lewiner"`` (skimage, the same mesh as :func:`~genie_inr.mesh.extract_mesh`) or ``"flying-edges"`` (VTK,
    several times faster, differs only in how ambiguous cells are triangulated)."""

    def __post_init__(self) -> None:
        check_marching_cubes_method(self.marching_cubes)
        check_band_settings(self.resolution, self.block, self.lipschitz)
        object.__setattr__(self, "lipschitz", float(self.lipschitz))
        object.__setattr__(self, "memory_budget", int(self.memory_budget))
