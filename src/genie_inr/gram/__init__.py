"""Features and the Gram operator G = H^T H (float64, chunked)."""

from genie_inr.gram.features import (
    DEFAULT_CHUNK,
    feature_dim,
    feature_matrix,
    feature_tensor,
)
from genie_inr.gram.operator import GramOperator, accumulate_gram, gram_matrix, gram_operator
from genie_inr.gram.sampled import sampled_gram

__all__ = [
    "DEFAULT_CHUNK",
    "GramOperator",
    "accumulate_gram",
    "feature_dim",
    "feature_matrix",
    "feature_tensor",
    "gram_matrix",
    "gram_operator",
    "sampled_gram",
]
