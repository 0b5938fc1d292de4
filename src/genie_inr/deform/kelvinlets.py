"""Regularized Kelvinlets (de Goes & James, SIGGRAPH 2017): grab, twist and scale brushes.

A regularized Kelvinlet is the closed-form displacement of an infinite linear-elastic medium
under a force spread over a ball of radius ``eps`` (the regularization) about a centre c. With
r = x - c, r_eps = sqrt(|r|^2 + eps^2), shear modulus mu and Poisson ratio nu,

    a = 1 / (4 pi mu),  b = a / (4 (1 - nu)),

- grab (a force f):      u(x) = [(a - b) / r_eps I + b / r_eps^3 r r^T + a eps^2 / (2 r_eps^3) I] f
- twist (a torque q):    u(x) = -a (1 / r_eps^3 + 3 eps^2 / (2 r_eps^5)) (q x r)
- scale (a pinch s):     u(x) = (2 b - a) (1 / r_eps^3 + 3 eps^2 / (2 r_eps^5)) s r

Each brush here is normalized by its value at the centre, so the user gives the effect there
instead of a force: the grab moves c by exactly ``move``; the twist turns the points near c by
``angle``; the scale scales the neighbourhood of c by ``factor``. After that normalization the
material constants cancel except b / a = 1 / (4 (1 - nu)), which shapes the grab; mu drops out.

``biscale`` uses the bi-scale extrapolation of the paper (Sec. 6), K_eps - K_{2 eps} normalized
the same way: the far field then decays as 1 / |r|^3 instead of 1 / |r|, which keeps a brush local.
Both fields are divergence-free for nu = 0.5 (an incompressible material).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.deform.defaults import DEFAULT_POISSON_RATIO
from genie_inr.errors import GenieInputError

#: The second radius of the bi-scale extrapolation, as a multiple of the first.
BISCALE_RATIO = 2.0


def check_poisson_ratio(poisson_ratio: float) -> None:
    """Raise unless -1 < nu <= 0.5, the range of a stable isotropic material."""
    if not (-1.0 < poisson_ratio <= 0.5) or not np.isfinite(poisson_ratio):
        raise GenieInputError(f"Poisson ratio must be in (-1, 0.5], got {poisson_ratio}")


def _check_brush(X: ArrayLike, center: ArrayLike, radius: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    P = np.asarray(X, dtype=np.float64)
    c = np.asarray(center, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != 3:
        raise GenieInputError(f"points must have shape (n, 3), got {P.shape}")
    if c.shape != (3,) or not np.all(np.isfinite(c)):
        raise GenieInputError(f"brush centre must be 3 finite numbers, got {c.tolist()}")
    _check_radius(radius)
    return P, c


def _check_radius(radius: float) -> None:
    if not (radius > 0.0 and np.isfinite(radius)):
        raise GenieInputError(f"brush radius must be a positive number, got {radius}")


def _check_move(move: ArrayLike) -> NDArray[np.float64]:
    m = np.asarray(move, dtype=np.float64)
    if m.shape != (3,) or not np.all(np.isfinite(m)):
        raise GenieInputError(f"grab move must be 3 finite numbers, got {m.tolist()}")
    return m


def _checked_distances(distances: ArrayLike) -> NDArray[np.float64]:
    rho = np.asarray(distances, dtype=np.float64)
    if not np.all(np.isfinite(rho)) or np.any(rho < 0.0):
        raise GenieInputError("distances from the brush centre must be finite and non-negative")
    return rho


def _radii(radius: float, biscale: bool) -> tuple[tuple[float, float], ...]:
    """(eps, sign) terms of the field: one Kelvinlet, or K_eps - K_{2 eps}."""
    return ((radius, 1.0), (BISCALE_RATIO * radius, -1.0)) if biscale else ((radius, 1.0),)


def _radial_profile(r: NDArray[np.float64], eps: float) -> NDArray[np.float64]:
    """Return 1 / r_eps^3 + 3 eps^2 / (2 r_eps^5) (n,), the profile shared by twist and scale."""
    re2 = np.einsum("ij,ij->i", r, r) + eps**2
    return re2**-1.5 + 1.5 * eps**2 * re2**-2.5


def _radial_profile_sum(r: NDArray[np.float64], radius: float, biscale: bool) -> tuple[NDArray[np.float64], float]:
    """Return (p (n,), p(0)): the twist's and scale's radial profile summed over the brush's radii."""
    p = np.zeros(len(r))
    at_center = 0.0
    for eps, sign in _radii(radius, biscale):
        p += sign * _radial_profile(r, eps)
        at_center += sign * 2.5 / eps**3
    return p, at_center


def grab_displacement(
    X: ArrayLike,
    center: ArrayLike,
    radius: float,
    move: ArrayLike,
    poisson_ratio: float = DEFAULT_POISSON_RATIO,
    biscale: bool = False,
) -> NDArray[np.float64]:
    """Return the grab Kelvinlet displacement (n, 3) at points X (n, 3), with u(center) = move.

    Parameters
    ----------
    X : (n, 3) points.
    center : (3,) brush centre c.
    radius : regularization radius eps (> 0): the size of the brush.
    move : (3,) displacement of the centre.
    poisson_ratio : nu in (-1, 0.5]; 0.5 is incompressible (divergence-free).
    biscale : use K_eps - K_{2 eps}, decaying as 1 / |r|^3.

    Examples
    --------
    >>> u = grab_displacement([[0.0, 0.0, 0.0], [5.0, 0.0, 0.0]], [0, 0, 0], 0.5, [0.0, 0.1, 0.0])
    >>> u[0].round(12).tolist(), bool(abs(u[1, 1]) < 0.02)
    ([0.0, 0.1, 0.0], True)
    """
    P, c = _check_brush(X, center, radius)
    check_poisson_ratio(poisson_ratio)
    m = _check_move(move)
    r = P - c
    alpha, beta = _grab_field(np.einsum("ij,ij->i", r, r), radius, poisson_ratio, biscale)
    beta *= r @ m
    u = np.multiply.outer(alpha, m)
    u += beta[:, None] * r
    return u


def _grab_field(
    rr: NDArray[np.float64], radius: float, poisson_ratio: float, biscale: bool
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return (alpha, beta) (n,) with u = alpha m + beta (r . m) r at |r|^2 ``rr``, normalized so that u(center) = m.

    With a = 1, each Kelvinlet K_eps f = a_eps f + b_eps (r . f) r has per-point scalars
    a_eps = (1 - b/a) / r_eps + eps^2 / (2 r_eps^3) and b_eps = (b/a) / r_eps^3, r_eps = sqrt(|r|^2 + eps^2);
    K(0) = ((1 - b/a) + 1/2) / eps times I. The field costs a few passes over n numbers per term, with the
    signs and the normalization folded into each term's constants.
    """
    b_over_a = 1.0 / (4.0 * (1.0 - poisson_ratio))
    terms = _radii(radius, biscale)
    at_center = sum(sign * ((1.0 - b_over_a) / eps + 0.5 / eps) for eps, sign in terms)
    alpha, beta = np.zeros(len(rr)), np.zeros(len(rr))
    for eps, sign in terms:
        q = rr + eps**2
        inverse = np.sqrt(q)
        np.divide(1.0, inverse, out=inverse)  # 1 / r_eps
        cubed = inverse / q  # 1 / r_eps^3
        scale = sign / at_center
        alpha += (scale * (1.0 - b_over_a)) * inverse
        alpha += (scale * 0.5 * eps**2) * cubed
        beta += (scale * b_over_a) * cubed
    return alpha, beta


def grab_displacement_envelope(
    distances: ArrayLike,
    radius: float,
    move: ArrayLike,
    poisson_ratio: float = DEFAULT_POISSON_RATIO,
    biscale: bool = False,
) -> NDArray[np.float64]:
    """Return the largest |u| (n,) of the grab Kelvinlet over the points at each distance rho (n,) from its centre.

    u = alpha(rho) m + beta(rho) (r . m) r with scalars that depend on rho = |r| only, so over the
    directions at one distance |u|^2 = alpha^2 |m|^2 + (r . m)^2 (2 alpha beta + beta^2 rho^2) is linear
    in (r . m)^2, and its largest value is max(|alpha|, |alpha + beta rho^2|)^2 |m|^2 (r across or along m).

    Examples
    --------
    >>> float(grab_displacement_envelope([0.0], 0.5, [0.0, 0.3, 0.4])[0])  # the centre moves by |move|
    0.5
    """
    rho = _checked_distances(distances)
    check_poisson_ratio(poisson_ratio)
    _check_radius(radius)
    m = _check_move(move)
    alpha, beta = _grab_field(rho * rho, radius, poisson_ratio, biscale)
    return np.maximum(np.abs(alpha), np.abs(alpha + beta * rho * rho)) * float(np.linalg.norm(m))


def twist_angles(X: ArrayLike, center: ArrayLike, radius: float, angle: float, biscale: bool = False) -> NDArray:
    """Return the twist Kelvinlet's rotation angle (n,) in radians at points X (n, 3).

    The twist field is u = w(|r|) q x r: a rotation about the axis q through the centre at a rate
    that depends only on |r|, which such a rotation leaves unchanged. Its flow is therefore exactly
    the rotation of each point by w(|r|) |q| t; normalized so that the angle at the centre is ``angle``.
    """
    P, c = _check_brush(X, center, radius)
    w, at_center = _radial_profile_sum(P - c, radius, biscale)
    return angle * w / at_center


def _profile_ratio(distances: ArrayLike, radius: float, biscale: bool) -> NDArray[np.float64]:
    """Return p(rho) / p(0) (n,) of the twist's and scale's radial profile at distances rho (n,) from the centre."""
    rho = _checked_distances(distances)
    _check_radius(radius)
    p, at_center = _radial_profile_sum(np.stack([rho, np.zeros_like(rho), np.zeros_like(rho)], axis=1), radius, biscale)
    return p / at_center


def twist_displacement_envelope(
    distances: ArrayLike, radius: float, angle: float, biscale: bool = False
) -> NDArray[np.float64]:
    """Return a bound (n,) on the twist's |u| over the points at each distance rho (n,) from its centre.

    The twist turns every point at distance rho by alpha = angle p(rho) / p(0) about an axis through the centre,
    which moves it by 2 |sin(alpha / 2)| times its distance to the axis: at most min(2, |alpha|) rho.

    Examples
    --------
    >>> twist_displacement_envelope([0.0, 0.1], 0.5, np.pi / 2).round(4).tolist()  # a quarter turn at the centre
    [0.0, 0.1447]
    """
    rho = np.asarray(distances, dtype=np.float64)
    return np.minimum(2.0, np.abs(angle * _profile_ratio(rho, radius, biscale))) * rho


def scale_displacement_envelope(
    distances: ArrayLike, radius: float, factor: float, biscale: bool = False
) -> NDArray[np.float64]:
    """Return the scale Kelvinlet's |u| (n,) at each distance rho (n,) from its centre: |factor - 1| |p| / p(0) rho.

    The field is radial, (factor - 1) p(|r|) / p(0) r, so this is its size at every point at that distance.

    Examples
    --------
    >>> float(scale_displacement_envelope([0.01], 0.5, 1.2)[0].round(6))  # near the centre, about (1.2 - 1) rho
    0.001998
    """
    rho = np.asarray(distances, dtype=np.float64)
    return np.abs((factor - 1.0) * _profile_ratio(rho, radius, biscale)) * rho


def scale_displacement(
    X: ArrayLike,
    center: ArrayLike,
    radius: float,
    factor: float,
    poisson_ratio: float = DEFAULT_POISSON_RATIO,
    biscale: bool = False,
) -> NDArray[np.float64]:
    """Return the scale Kelvinlet displacement (n, 3): the neighbourhood of the centre scaled by ``factor``.

    The field is (factor - 1) p(|r|) / p(0) r with p the radial profile; the material enters only
    through the sign and size of 2b - a, which vanishes for nu = 0.5 (an incompressible material
    cannot change volume), so that case is refused.
    """
    P, c = _check_brush(X, center, radius)
    check_poisson_ratio(poisson_ratio)
    if poisson_ratio >= 0.5:
        raise GenieInputError("the scale brush needs Poisson ratio < 0.5: an incompressible material keeps its volume")
    if not (factor > 0.0 and np.isfinite(factor)):
        raise GenieInputError(f"scale factor must be a positive number, got {factor}")
    r = P - c
    p, at_center = _radial_profile_sum(r, radius, biscale)
    return (factor - 1.0) * (p / at_center)[:, None] * r
