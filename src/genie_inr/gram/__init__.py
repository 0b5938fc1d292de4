"""Features and the Gram operator G = H^T H (float64, chunked)."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.gram.features import (
        DEFAULT_CHUNK,
        HOST_CHUNK,
        feature_dim,
        feature_matrix,
        feature_matrix_bytes,
        feature_tensor,
        host_features,
    )
    from genie_inr.gram.operator import GramOperator, accumulate_gram, gram_matrix, gram_operator
    from genie_inr.gram.sampled import sampled_gram
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = [
    "DEFAULT_CHUNK",
    "HOST_CHUNK",
    "GramOperator",
    "accumulate_gram",
    "feature_dim",
    "feature_matrix",
    "feature_matrix_bytes",
    "feature_tensor",
    "host_features",
    "gram_matrix",
    "gram_operator",
    "sampled_gram",
]
