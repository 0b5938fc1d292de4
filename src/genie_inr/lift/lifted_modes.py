"""The deformation modes of a lifted model, and what its spectrum says against the plain model's.

A lifted mode v = (v_1, ..., v_K), one block v_k of D + 1 weights per function, is the field change
sum_k psi_k(x) v_k^T [h(x); 1]; its eigenvalue is that change's sum of squares over the samples, as for a
plain mode. Two facts make the lifted spectrum readable:

- **The plain modes sit inside it.** Weights equal on every function, v_k = u / sqrt(K), give the plain
  field u^T [h; 1] (the psi_k sum to 1) at norm |u|, so each plain mode is a lifted direction with Rayleigh
  quotient lambda_j / K. By Courant-Fischer the lifted eigenvalues then satisfy lambda'_j >= lambda_j / K:
  what the plain model can do, the lifted one can too, spread over its K functions.
- **The rest are local.** The other directions vary their weights from function to function, so their
  changes live where those functions' supports are. :attr:`LiftedSpectrum.participation` counts, per mode,
  over how many functions its weight is spread: about K for a global mode, a few for a local one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse.linalg
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError
from genie_inr.lift.lifted_features import lifted_features
from genie_inr.lift.lifted_gram import lifted_gram
from genie_inr.lift.lifted_model import LiftedModel
from genie_inr.modes import canonical_signs, check_mode_count


@dataclass(frozen=True)
class LiftedSpectrum:
    """The top-k eigenpairs of a lifted Gram G' = H'^T H' and the plain Gram's, over the same samples."""

    eigenvalues: NDArray[np.float64]
    """(k,) lambda'_1 >= ... >= lambda'_k of G' (float64)."""
    vectors: NDArray[np.float64]
    """(K (D + 1), k) unit eigenvectors, column j the lifted mode j (blocks of D + 1 per function)."""
    plain_eigenvalues: NDArray[np.float64]
    """(k,) the top eigenvalues lambda_j of the base model's Gram of [h; 1] at the same samples."""
    num_functions: int
    """K."""
    num_points: int
    """N."""

    @property
    def participation(self) -> NDArray[np.float64]:
        """(k,) per mode, (sum_k |v_k|^2)^2 / sum_k |v_k|^4: the functions its weight spreads over, in [1, K]."""
        blocks = self.vectors.reshape(self.num_functions, -1, self.vectors.shape[1])
        share = np.sum(blocks**2, axis=1)  # (K, k)
        return np.sum(share, axis=0) ** 2 / np.maximum(np.sum(share**2, axis=0), 1e-300)

    @property
    def plain_bound(self) -> NDArray[np.float64]:
        """(k,) lambda_j / K: the floor each lifted eigenvalue stands on (see the module)."""
        return self.plain_eigenvalues / self.num_functions

    def explained_fraction(self, weights: ArrayLike) -> float:
        """Return the share ||V_k^T w||^2 / ||w||^2 of a head's lifted weights (K (D + 1),) in the top-k modes."""
        w = np.asarray(weights, dtype=np.float64)
        if w.shape != (self.vectors.shape[0],):
            raise GenieInputError(f"weight vector has {w.size} entries, the lifted modes have {self.vectors.shape[0]}")
        c = self.vectors.T @ w
        return float(c @ c / max(float(w @ w), 1e-300))


def lifted_spectrum(model: LiftedModel, X: ArrayLike, k: int) -> LiftedSpectrum:
    """Return the top-``k`` lifted modes at samples X (N, 3) and the plain Gram's top-``k`` eigenvalues.

    G' is formed by knot cell (:func:`~genie_inr.lift.lifted_gram`) and only its top k eigenpairs are
    computed (Lanczos), in float64; the plain Gram is the (D + 1)-square block sum of the same features.

    Examples
    --------
    >>> from genie_inr.lift import lift
    >>> from genie_inr.model import Siren, SirenConfig
    >>> model = lift(Siren(SirenConfig(hidden_dim=8, hidden_layers=2, skip_in=())), cells=3)
    >>> s = lifted_spectrum(model, np.random.default_rng(0).uniform(-1, 1, (3000, 3)), k=5)
    >>> bool(np.all(s.eigenvalues >= s.plain_bound * (1 - 1e-9)))
    True
    """
    features = lifted_features(model, X)
    dim, d = features.dim, features.function_dim
    check_mode_count(k, dim)
    G = lifted_gram(features).G
    if k < dim // 2:
        lam, V = scipy.sparse.linalg.eigsh(G, k=k, which="LA", v0=np.ones(dim) / np.sqrt(dim))
    else:
        lam, V = np.linalg.eigh(G)
    order = np.argsort(lam)[::-1][:k]
    lam, V = np.clip(lam[order], 0.0, None), canonical_signs(V[:, order])
    plain = G.reshape(features.num_functions, d, features.num_functions, d).sum(axis=(0, 2))
    plain_lam = np.clip(np.linalg.eigvalsh(plain)[::-1][: min(k, d)], 0.0, None)
    plain_lam = np.r_[plain_lam, np.zeros(k - len(plain_lam))]
    if not (np.all(np.isfinite(lam)) and np.all(np.isfinite(V))):
        raise GenieInputError("the lifted Gram's eigenpairs are not finite: the model's features are too large")
    return LiftedSpectrum(lam, V, plain_lam, features.num_functions, features.num_points)
