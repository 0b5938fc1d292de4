"""The brush of ``deform`` and ``edit --brush``: a regularized Kelvinlet (grab, twist, scale) or a hinge bend."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.deform.defaults import DEFAULT_POISSON_RATIO


@dataclass(frozen=True, kw_only=True)
class BrushOptions:
    """One brush stroke: its kind, where it acts, how far it moves, and the material."""

    brush: str | None = None
    """grab, twist, scale (Kelvinlets) or bend."""
    center: tuple[float, float, float] | None = None
    """Brush centre."""
    radius: float | None = None
    """Kelvinlet radius eps, or the bent ball's radius."""
    move: tuple[float, float, float] | None = None
    """grab: displacement of the centre."""
    angle: float | None = None
    """twist, bend: rotation angle in degrees."""
    axis: tuple[float, float, float] | None = None
    """twist, bend: rotation axis."""
    factor: float | None = None
    """scale: scale factor at the centre."""
    hinge: tuple[float, float, float] | None = None
    """bend: a point of the hinge line."""
    falloff: float | None = None
    """bend and selections: width of the smooth falloff."""
    poisson_ratio: float = DEFAULT_POISSON_RATIO
    """grab, scale: the material's Poisson ratio in (-1, 0.5]."""
    biscale: bool = False
    """Kelvinlets: bi-scale field, decaying as 1/r^3 (more local)."""
    selection: str | None = None
    """Vertex selection file (0-based indices): the brush acts on these vertices, with a smooth falloff."""
