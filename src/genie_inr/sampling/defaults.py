"""Sampling's defaults, as plain values: this module imports nothing, so the CLI's parser reads them without numpy."""

#: The edit samples of the paper's studies and the demo: half in a Gaussian band of width 0.05 around
#: the surface, half uniform in the box (syntax of :func:`~genie_inr.sampling.parse_distribution`).
EDIT_SAMPLING = "0.5*band:0.05+0.5*volumetric"
#: Sample points N of a Gram by default, everywhere one is built (modes, edits, design spaces, the studies), so
#: that every command builds the same Gram of a model unless told otherwise.
DEFAULT_GRAM_SAMPLES = 100_000
