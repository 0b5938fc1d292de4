"""Gram operators over sampling distributions, with points drawn chunk by chunk."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from genie_inr.gram.features import DEFAULT_CHUNK
from genie_inr.gram.operator import GramAccumulation, GramOperator, accumulate_gram
from genie_inr.model import EditableModel
from genie_inr.sampling import Distribution
from genie_inr.shapes import Shape

if TYPE_CHECKING:
    from typing_extensions import Unpack


def sampled_gram(
    model: EditableModel,
    shape: Shape,
    distribution: Distribution,
    num_points: int,
    seed: int = 0,
    bias: bool = True,
    **accumulation: Unpack[GramAccumulation],
) -> GramOperator:
    """Return G for ``num_points`` points of ``distribution`` around ``shape``, never holding them all.

    Chunk i draws its points from its own child seed of ``seed``, so the result is reproducible for a given
    (seed, chunk_size) and memory stays O(chunk_size x D) for any N. Chunk i's seed depends on (seed, i)
    alone, so under ``torchrun`` (where the chunks are shared out over the ranks, see :func:`accumulate_gram`)
    the points summed over are the same for every world size. ``accumulation`` takes the keywords of
    :func:`accumulate_gram` (``normalize``, ``chunk_size``, ``progress``, ``group``) with their defaults.
    """
    chunk_size = accumulation.get("chunk_size", DEFAULT_CHUNK)
    chunks = -(-num_points // chunk_size)
    seeds = np.random.SeedSequence(seed).spawn(chunks)

    def chunk_points(i: int) -> np.ndarray:
        size = min(chunk_size, num_points - i * chunk_size)
        return distribution.sample(shape, size, seeds[i])

    return accumulate_gram(model, chunk_points, num_points, bias, **accumulation)
