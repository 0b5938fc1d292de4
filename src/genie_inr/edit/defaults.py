"""The edits' defaults and choices, as plain values: this module imports nothing, so the CLI's parser reads them
without numpy, SciPy or torch."""

#: Ridge of every solve, relative to the matrix it regularizes (:func:`~genie_inr.edit.ridge_solver.absolute_ridge`).
DEFAULT_RIDGE = 1e-12
#: What the relative ridge multiplies: the largest eigenvalue, or the trace over the dimension.
RIDGE_SCALES = ("lambda_max", "trace")
#: Solvers of the ridge system (see :mod:`genie_inr.edit.ridge_solver`).
SOLVE_METHODS = ("cholesky", "eigh", "pinv")

#: Brush targets: first order in u, the SDF transported along u, the SDF pulled back through x + u, or the
#: signed distance to the stroked surface (the pullback near the surface).
TARGET_ORDERS = ("linear", "transported", "pullback", "distance")
#: Weight of a keep-region sample relative to the others (the drag's own samples have weight 1).
DEFAULT_KEEP_WEIGHT = 100.0
#: Falloff radius of a drag when none is given (normalized frame): the CLI's, the viewer's and the studies' default.
DEFAULT_DRAG_RADIUS = 0.15
#: Without a keep region or a far distance, the far surface begins this many drag (or brush) radii from the handles.
FAR_RADII = 3.0

#: Offset t of the normal rows of :func:`~genie_inr.edit.point_cloud_rows` (normalized units); keep it above the
#: scan's noise.
NORMAL_OFFSET = 0.05
#: Default weight of the field's mean-square change over the domain against the mean-square row residual.
SMOOTHNESS = 1e-2
#: Default tolerance (SDF units) for "a point lies on the edited surface": the 128^3 grid step is 0.0157.
POINT_TOLERANCE = 2e-3
