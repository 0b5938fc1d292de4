"""The deformation families' names and default amplitude, as plain values: this module imports nothing, so the
CLI's parser reads them without numpy or trimesh."""

#: The families of :data:`~genie_inr.families.FAMILIES`, by the name of the base shape each deforms.
FAMILY_NAMES = ("sphere", "ellipsoid", "torus", "cylinder", "sheet")
#: Default amplitude, in units of the shape's size (0.1 moves the surface by at most 0.09).
DEFAULT_FAMILY_AMPLITUDE = 0.1
