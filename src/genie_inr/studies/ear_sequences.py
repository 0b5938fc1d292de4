"""The two authored bunny edits of the external-edit study, made with :mod:`genie_inr.deform`.

Both act on the closed Stanford bunny (``bunny-closed``, y up) in its normalized frame, where the
ears rise above y = 0.6: one ear near x = -0.6 (behind), the other near x = -0.1.

- ear lift: a hinge bend of both ears about the z axis through their base, from lowered (tilted
  back by :data:`EAR_LIFT_ANGLE`) to the scan's pose; step 0 is lowered, the last step is the scan.
- ear pull: a bi-scale grab Kelvinlet at the front ear's upper half, pulling it sideways and back.
"""

from __future__ import annotations

from genie_inr.deform import Deformation, deformation_sequence
from genie_inr.shapes import Shape

#: Bend of the ear lift: the ears' ball, the hinge line at their base, and the lowering angle.
EAR_LIFT_ANGLE = -30.0
EAR_LIFT = Deformation(
    "bend",
    center=(-0.32, 0.72, -0.25),
    radius=0.28,
    angle_degrees=EAR_LIFT_ANGLE,
    axis=(0.0, 0.0, 1.0),
    hinge=(-0.35, 0.5, -0.2),
    falloff=0.12,
)
#: Grab of the ear pull: centre on the front ear, brush radius, and the pull of that centre.
EAR_PULL = Deformation(
    "grab", center=(-0.05, 0.78, -0.12), radius=0.12, move=(0.3, 0.0, 0.25), poisson_ratio=0.4, biscale=True
)


def ear_lift_sequence(base: Shape, steps: int) -> list[Shape]:
    """Return ``steps`` shapes from ears lowered (index 0) to the base's pose (last), same faces."""
    lowered = deformation_sequence(base.V, EAR_LIFT, steps)[::-1]
    return [Shape(f"ear lift {k}/{steps - 1}", V, base.F, base.normalization) for k, V in enumerate(lowered)]


def ear_pull_sequence(base: Shape, steps: int) -> list[Shape]:
    """Return ``steps`` shapes from the base (index 0) to the fully pulled ear (last), same faces."""
    pulled = deformation_sequence(base.V, EAR_PULL, steps)
    return [Shape(f"ear pull {k}/{steps - 1}", V, base.F, base.normalization) for k, V in enumerate(pulled)]
