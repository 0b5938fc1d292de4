"""The sample points of a Gram or an edit (``modes``, ``edit``, ``space``): distribution, N, seed, base and bias."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.shared_options import SeedOption
from genie_inr.sampling.defaults import DEFAULT_GRAM_SAMPLES


@dataclass(frozen=True, kw_only=True)
class SamplingOptions(SeedOption):
    """Where the Gram's or the edit's N points are drawn, around which surface, and with which features."""

    sampling: str = "volumetric"
    """Sampling distribution mu: volumetric, surface, band:W, thin-band, thick-band, or a mixture like
    {sampling.EDIT_SAMPLING}."""
    n: int = DEFAULT_GRAM_SAMPLES
    """Number of sample points N."""
    base: str | None = None
    """The model's base shape (mesh file or name), in the model's original frame."""
    bias: bool = True
    """Include the last-layer bias as a constant feature; --no-bias is the authors' protocol."""
