"""Features and the Gram operator G = H^T H (float64, chunked)."""

from genie_inr.gram.features import (
    DEFAULT_CHUNK,
    HOST_CHUNK,
    feature_dim,
    feature_matrix,
    feature_tensor,
    host_features,
)
from genie_inr.gram.operator import GramOperator, accumulate_gram, gram_matrix, gram_operator
from genie_inr.gram.sampled import sampled_gram

__all__ = [
    "DEFAULT_CHUNK",
    "HOST_CHUNK",
    "GramOperator",
    "accumulate_gram",
    "feature_dim",
    "feature_matrix",
    "feature_tensor",
    "host_features",
    "gram_matrix",
    "gram_operator",
    "sampled_gram",
]
