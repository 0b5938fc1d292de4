"""The brushes and their material default, as plain values: this module imports nothing, so the CLI's parser
reads them without numpy."""

#: The deformation brushes: regularized Kelvinlets (grab, twist, scale) and the hinge bend.
BRUSHES = ("grab", "twist", "scale", "bend")

#: The default Poisson ratio: nearly incompressible, like rubber (Blender's default is 0.4 too).
DEFAULT_POISSON_RATIO = 0.4
