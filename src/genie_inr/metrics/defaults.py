"""The metrics' defaults, as plain values: this module imports nothing, so the CLI's parser reads them without
numpy or trimesh."""

#: Points sampled on each surface for the Chamfer and Hausdorff distances.
DEFAULT_SAMPLES = 100_000
