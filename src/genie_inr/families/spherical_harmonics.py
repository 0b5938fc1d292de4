"""Real spherical harmonics Y_lm, and the Laplace-Beltrami eigenpairs of a mesh to check them against."""

from __future__ import annotations

import igl
import numpy as np
import scipy.sparse
import scipy.sparse.linalg
from numpy.typing import ArrayLike, NDArray
from scipy.special import sph_harm_y


def real_spherical_harmonic(l: int, m: int, directions: ArrayLike) -> NDArray[np.float64]:  # noqa: E741
    """Return the real, orthonormal spherical harmonic Y_lm (n,) at unit directions (n, 3).

    Convention: Y_l0 = Y_l^0; for m > 0, sqrt(2) (-1)^m Re Y_l^m; for m < 0, sqrt(2) (-1)^m Im Y_l^|m|,
    with the complex Y_l^m of SciPy (polar angle from +z). Orthonormal: the integral of Y_lm Y_l'm'
    over the unit sphere is delta_ll' delta_mm'.
    """
    if abs(m) > l:
        raise ValueError(f"|m| must be <= l, got l={l}, m={m}")
    U = np.asarray(directions, dtype=np.float64)
    U = U / np.linalg.norm(U, axis=1, keepdims=True)
    polar = np.arccos(np.clip(U[:, 2], -1.0, 1.0))
    azimuth = np.arctan2(U[:, 1], U[:, 0])
    Y = sph_harm_y(l, abs(m), polar, azimuth)
    if m == 0:
        return np.real(Y)
    sign = (-1.0) ** m
    return np.sqrt(2.0) * sign * (np.real(Y) if m > 0 else np.imag(Y))


def laplace_beltrami_eigenpairs(V: ArrayLike, F: ArrayLike, k: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the k smallest eigenvalues (k,) and mass-orthonormal eigenvectors (n, k) of -Delta on a mesh.

    Solves L phi = -lambda M phi with libigl's cotangent Laplacian L and Voronoi mass matrix M.
    On the unit sphere lambda approaches l (l + 1), with multiplicity 2l + 1.
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    L = -scipy.sparse.csc_matrix(igl.cotmatrix(V, F))
    M = scipy.sparse.csc_matrix(igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_VORONOI))
    lam, phi = scipy.sparse.linalg.eigsh(L, k=k, M=M, sigma=-1e-6, which="LM")
    order = np.argsort(lam)
    return lam[order], phi[:, order]
