"""How much memory the surface samples of a distance measurement take (this module imports nothing)."""


def surface_samples_bytes(n: int) -> int:
    """Return the memory estimate of n points sampled on each of two surfaces with normals, faces and distances.

    >>> surface_samples_bytes(100_000)
    19200000
    """
    return int(n) * 2 * 96
