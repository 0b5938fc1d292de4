"""Meshing's defaults and limits, as plain values: this module imports nothing, so the CLI's parser reads them
without numpy or torch."""

#: Fewest grid nodes per axis of any meshing grid.
MIN_RESOLUTION = 8

DEFAULT_MEMORY_BUDGET = 2 * 1024**3
"""Bytes of cached features (coarse corners plus fine blocks) a mesher may hold by default."""

#: Marching-cubes implementations: skimage's Lewiner (the default, as ``extract_mesh``) or VTK's flying edges.
MARCHING_CUBES_METHODS = ("lewiner", "flying-edges")

MODE_AMPLITUDE = 0.03
"""Default rms normal displacement (SDF units) a mode is drawn at: 1.7% of the normalized shape's 1.8 extent."""

#: Halvings of the requested amplitude before a direction is reported as not clean.
HALVINGS = 4
