"""How much memory a grid pass takes: the estimates the CLI checks before it allocates (this module imports nothing)."""

#: Bytes per grid node of a dense meshing pass: the float64 node coordinates (24), values (8) and the
#: float32 network input and outputs of a batch, rounded up.
GRID_NODE_BYTES = 48


def grid_bytes(resolution: int) -> int:
    """Return the memory estimate of one dense pass over a resolution^3 grid.

    >>> grid_bytes(128)
    100663296
    """
    return int(resolution) ** 3 * GRID_NODE_BYTES


def grid_features_bytes(resolution: int, dim: int) -> int:
    """Return the memory estimate of cached float32 grid features (R^3, D) plus the dense pass."""
    return grid_bytes(resolution) + int(resolution) ** 3 * int(dim) * 4
