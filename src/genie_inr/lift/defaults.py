"""The lift's defaults and choices, as plain values: this module imports nothing, so the CLI's parser reads them
without numpy or torch."""

#: The B-spline degrees offered: 2 (C^1 across knot planes) and 3 (C^2).
DEGREES = (2, 3)
#: The degree of a lift when none is given.
DEFAULT_DEGREE = 2
#: The most functions per axis a checkpoint may be lifted onto: m = 16 gives 4,096 functions and 528,384
#: unknowns per head of the authors' network, far past what a dense lifted Gram can hold.
MAX_FUNCTIONS_PER_AXIS = 16
#: Sample points N of a lifted edit when none are given, half the plain edit's: the lifted Gram costs N (2 degree
#: + 1)^3 (D + 1)(D + 2) / 2 multiply-adds, and at m = 4 its 8,256 unknowns get 6 samples each (the drag and squeeze
#: measurements of docs/lifted-edits.md use this N).
DEFAULT_LIFTED_SAMPLES = 50_000
#: Relative ridge of a lifted solve: gamma = ridge x lambda_max(G'), the default of every lifted edit.
DEFAULT_LIFTED_RIDGE = 1e-8
#: How a lifted drag solves: free only the functions near the handles, or all of them.
DRAG_SOLVES = ("local", "full")
#: The lifted drag's solve by default (the measurements behind it: docs/lifted-edits.md).
DEFAULT_DRAG_SOLVE = "local"
