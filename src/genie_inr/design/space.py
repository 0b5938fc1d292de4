"""The design space: a model's head moved along its top-k Gram modes, f(x; c) = f0(x) + [h(x); 1]^T V_k S c.

c (k,) is in SDF units: S = diag(1 / rms_k) with rms_k = sqrt(lambda_k / N), the scaling of
:func:`genie_inr.edit.mode_parameters` (column j of V_k S is ``mode_parameters(modes, {j: 1})``:
:func:`genie_inr.edit.mode_basis`), so c_j = 0.01 changes the SDF by 0.01 in rms over the Gram's
samples. The parameters of the head are theta(c) = theta0 + B c with B = V_k S (D, k); everything
downstream of c is linear in c (:meth:`DesignSpace.field_basis`), which is what makes the space
cheap to evaluate, mesh and differentiate.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray
from torch import nn

from genie_inr.checkpoint import Checkpoint, checkpoint_with_edits, edit_record
from genie_inr.edit import edited_copy, mode_basis
from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_dim, feature_matrix, sampled_gram
from genie_inr.mesh import NarrowBandMesher, connected_pieces, largest_clean_step, model_surface_shape
from genie_inr.model import EditableModel, head_parameters, last_layer, trunk_fingerprint
from genie_inr.modes import check_mode_count, deformation_modes, explained_fraction
from genie_inr.sampling import DEFAULT_GRAM_SAMPLES, Distribution, distribution_needs_surface, parse_distribution
from genie_inr.shapes import Shape, make_shape

#: Start amplitude (SDF units) of the search in :meth:`DesignSpace.bounds`, halved as ``study modes`` does.
BOUNDS_AMPLITUDE = 0.2
#: Grid resolution of the meshes that :meth:`DesignSpace.bounds` checks.
BOUNDS_RESOLUTION = 64
#: Points per feature evaluation in :meth:`DesignSpace.field_basis` (bounds memory to chunk x D floats).
FIELD_CHUNK = 32768
#: Most Gram samples a space may record: N enters the scaling sqrt(N / lambda) as a float, exact up to 2^53.
MAX_NUM_POINTS = 2**53
#: How far V_k^T V_k may be from the identity (eigh gives unit, orthogonal vectors to ~1e-15 x D).
ORTHONORMAL_TOLERANCE = 1e-6
#: Relative error allowed between B and V_k S, and between a stored scaling and ||B_j|| (a few ulps in practice).
SCALING_TOLERANCE = 1e-9
#: How far above 1 the explained fraction may round (k = D gives ||theta0||^2 / ||theta0||^2).
FRACTION_TOLERANCE = 1e-9
_TRUNK = re.compile(r"[0-9a-f]{64}")


@dataclass(frozen=True)
class SpaceBasis:
    """What defines a design space besides the model: the modes, their scaling and where they came from."""

    eigenvalues: NDArray[np.float64]
    """(D,) every eigenvalue of the unnormalized Gram H^T H, descending."""
    vectors: NDArray[np.float64]
    """(D, k) the top-k unit eigenvectors V_k."""
    basis: NDArray[np.float64]
    """(D, k) B = V_k S: column j is the parameter change of c_j = 1 (SDF units)."""
    num_points: int
    """N, the Gram's sample count."""
    sampling: str
    """The Gram's sampling distribution, in :func:`genie_inr.sampling.parse_distribution` syntax."""
    seed: int
    """The Gram's sampling seed."""
    bias: bool
    """Whether theta has the bias entry last."""
    trunk: str
    """:func:`genie_inr.model.trunk_fingerprint` of the model the Gram was computed for."""
    head_explained_fraction: float
    """||V_k V_k^T theta0||^2 / ||theta0||^2 for the head the space was built on."""
    scaling: NDArray[np.float64] = field(init=False)
    """(k,) S's diagonal, 1 / rms_j."""

    def __post_init__(self) -> None:
        check_space_basis(self)
        object.__setattr__(self, "scaling", np.linalg.norm(self.basis, axis=0))

    @property
    def k(self) -> int:
        """The number of modes."""
        return int(self.basis.shape[1])

    @property
    def spectrum_fraction(self) -> float:
        """sum_{j<k} lambda_j / sum_j lambda_j: the share of the Gram's energy in the top k modes."""
        total = float(np.sum(self.eigenvalues))
        return float(np.sum(self.eigenvalues[: self.k]) / total) if total > 0 else 0.0


def _float64_array(value: object, name: str, ndim: int) -> NDArray[np.float64]:
    if not isinstance(value, np.ndarray) or value.dtype != np.float64:
        dtype = value.dtype if isinstance(value, np.ndarray) else type(value).__name__
        raise GenieInputError(f"{name} must be a float64 array, got {dtype}")
    if value.ndim != ndim:
        raise GenieInputError(f"{name} must have {ndim} dimension{'s' if ndim > 1 else ''}, got shape {value.shape}")
    if not np.all(np.isfinite(value)):
        raise GenieInputError(f"{name} holds {int(np.sum(~np.isfinite(value)))} NaN or infinite values")
    return value


def _whole_number(value: object, name: str, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise GenieInputError(f"{name} must be a whole number, got {type(value).__name__}")
    if not low <= int(value) <= high:
        raise GenieInputError(f"{name} must be in {low}..{high}, got {int(value)}")
    return int(value)


def check_space_basis(spec: SpaceBasis) -> None:
    """Raise GenieInputError unless ``spec`` holds what :func:`compute_space_basis` makes.

    Checked: eigenvalues (D,) float64, finite, non-negative, descending, with a finite sum; V_k and B
    (D, k) float64 and finite with 1 <= k <= D; lambda_{k-1} > 0; V_k's columns orthonormal (to
    :data:`ORTHONORMAL_TOLERANCE`) and B = V_k diag(sqrt(N / lambda_j)) (to :data:`SCALING_TOLERANCE`), so no
    column is zero or scaled otherwise; 1 <= N <= :data:`MAX_NUM_POINTS`; a seed >= 0; a sampling text that
    :func:`~genie_inr.sampling.parse_distribution` reads back as itself; ``bias`` a bool; ``trunk`` 64 hex
    digits; the explained fraction finite in [0, 1] (1 + :data:`FRACTION_TOLERANCE` for rounding). A model's
    own checks (trunk, feature dimension, head) are :class:`DesignSpace`'s.
    """
    lam = _float64_array(spec.eigenvalues, "eigenvalues", 1)
    V = _float64_array(spec.vectors, "vectors", 2)
    B = _float64_array(spec.basis, "basis", 2)
    D, k = V.shape
    if len(lam) != D:
        raise GenieInputError(f"vectors have {D} rows but there are {len(lam)} eigenvalues (one per row)")
    if not 1 <= k <= D:
        raise GenieInputError(f"a space needs 1 <= k <= D = {D} modes, got k = {k}")
    if B.shape != V.shape:
        raise GenieInputError(f"basis has shape {B.shape}, the vectors {V.shape}: both must be (D, k) = ({D}, {k})")
    if np.any(lam < 0.0):
        raise GenieInputError("eigenvalues must be non-negative (those of H^T H)")
    if np.any(np.diff(lam) > 0.0):
        raise GenieInputError("eigenvalues must be in descending order")
    if not np.isfinite(np.sum(lam)):
        raise GenieInputError("eigenvalues sum to infinity")
    if not lam[k - 1] > 0.0:
        raise GenieInputError(f"eigenvalue {k - 1} is 0: a space's k modes all have positive eigenvalues")
    N = _whole_number(spec.num_points, "num_points", 1, MAX_NUM_POINTS)
    with np.errstate(over="ignore", invalid="ignore"):  # huge finite entries overflow: not orthonormal either
        departure = np.max(np.abs(V.T @ V - np.eye(k)))
    if not departure <= ORTHONORMAL_TOLERANCE:
        raise GenieInputError("vectors are not orthonormal columns (unit eigenvectors)")
    with np.errstate(over="ignore", divide="ignore"):
        scale = np.sqrt(N / lam[:k])
    if not np.all(np.isfinite(scale)):
        raise GenieInputError(f"the scaling sqrt(N / lambda) overflows for N = {N} and these eigenvalues")
    if np.any(np.abs(B - V * scale) > SCALING_TOLERANCE * scale):
        raise GenieInputError("basis is not vectors x sqrt(N / eigenvalue), column by column (B = V_k S)")
    _whole_number(spec.seed, "seed", 0, 2**128 - 1)
    if not isinstance(spec.sampling, str):
        raise GenieInputError(f"sampling must be text, got {type(spec.sampling).__name__}")
    described = parse_distribution(spec.sampling).describe()
    if described != spec.sampling:
        raise GenieInputError(
            f"sampling '{spec.sampling[:60]}' is not written as a space stores it ('{described[:60]}')"
        )
    if not isinstance(spec.bias, bool | np.bool_):
        raise GenieInputError(f"bias must be True or False, got {type(spec.bias).__name__}")
    if not (isinstance(spec.trunk, str) and _TRUNK.fullmatch(spec.trunk)):
        raise GenieInputError("trunk must be the 64 hex digits of a SHA-256 (genie_inr.model.trunk_fingerprint)")
    f = spec.head_explained_fraction
    if isinstance(f, bool) or not isinstance(f, float | int | np.floating) or not 0.0 <= f <= 1.0 + FRACTION_TOLERANCE:
        raise GenieInputError(f"head_explained_fraction must be a finite number in [0, 1], got {f!r}"[:200])


def compute_space_basis(
    model: EditableModel,
    head: int,
    k: int,
    distribution: Distribution,
    n: int,
    seed: int = 0,
    bias: bool = True,
    shape: Shape | None = None,
) -> SpaceBasis:
    """Return the top-k scaled modes of the Gram over n points of ``distribution`` (around ``shape``)."""
    check_mode_count(k, feature_dim(model, bias))
    if n < 1:
        raise GenieInputError(f"the Gram needs at least one sample point, got n = {n}")
    if shape is None:
        shape = model_surface_shape(model, head) if distribution_needs_surface(distribution) else make_shape("sphere")
    gram = sampled_gram(model, shape, distribution, n, seed, bias, progress=False)
    modes = deformation_modes(gram)
    if modes.eigenvalues[k - 1] <= 0.0:
        raise GenieInputError(f"mode {k - 1} has eigenvalue 0 on these samples: ask for fewer modes (k < {k})")
    basis = mode_basis(modes, k)
    theta = head_parameters(model, head, bias)
    return SpaceBasis(
        eigenvalues=modes.eigenvalues.copy(),
        vectors=modes.top(k).copy(),
        basis=basis,
        num_points=n,
        sampling=distribution.describe(),
        seed=seed,
        bias=bias,
        trunk=trunk_fingerprint(model),  # type: ignore[arg-type]
        head_explained_fraction=explained_fraction(modes, theta, k),
    )


def require_same_trunk(trunk: str, net: EditableModel) -> None:
    """Raise GenieInputError unless ``trunk`` is :func:`genie_inr.model.trunk_fingerprint` of ``net``."""
    own = trunk_fingerprint(net)  # type: ignore[arg-type]
    if trunk != own:
        raise GenieInputError(
            f"the design space was computed for another network trunk (fingerprint {trunk[:12]}..., this model's "
            f"is {own[:12]}...)"
        )


class DesignSpace(nn.Module):
    """A head's SDF as a differentiable function of k design coordinates c (SDF units).

    Parameters
    ----------
    model : a :class:`~genie_inr.checkpoint.Checkpoint` (kept for :meth:`checkpoint`) or an editable model.
    head : the head the space moves.
    k : the number of Gram modes (1..D).
    sampling : the Gram's distribution, a :class:`~genie_inr.sampling.Distribution` or its text
        (``volumetric``, ``band:0.05``, mixtures...).
    n, seed : the Gram's sample count and seed.
    bias : whether the bias is a parameter of the space (default).
    shape : the surface that surface and band sampling draw around (default: the head's own zero
        level set, meshed at 128^3); volumetric sampling ignores it.
    basis : a stored :class:`SpaceBasis` to use instead of computing the Gram (``k``, ``sampling``,
        ``n``, ``seed`` and ``bias`` are then its own); its trunk fingerprint must be the model's and
        its basis have one row per head parameter.

    Examples
    --------
    >>> import torch, genie_inr as gi
    >>> from genie_inr.demo import bundled_bunny_checkpoint
    >>> space = gi.DesignSpace(gi.load_checkpoint(bundled_bunny_checkpoint()), k=4, n=5000)
    >>> space(torch.zeros(10, 3), torch.zeros(3, 4)).shape  # 3 designs at 10 points
    torch.Size([3, 10])
    """

    theta0: torch.Tensor
    """(D,) the head's own parameters, float64 (a buffer)."""
    B: torch.Tensor
    """(D, k) the scaled basis V_k S, float64 (a buffer)."""

    def __init__(
        self,
        model: Checkpoint | EditableModel,
        head: int = 0,
        k: int = 20,
        sampling: Distribution | str = "volumetric",
        n: int = DEFAULT_GRAM_SAMPLES,
        seed: int = 0,
        bias: bool = True,
        shape: Shape | None = None,
        basis: SpaceBasis | None = None,
    ) -> None:
        super().__init__()
        self.source = model if isinstance(model, Checkpoint) else None
        net = model.model if isinstance(model, Checkpoint) else model
        last_layer(net)
        if basis is not None:
            if not isinstance(basis, SpaceBasis):
                raise GenieInputError(f"basis must be a SpaceBasis, got {type(basis).__name__}")
            bias = basis.bias  # the stored space says whether the bias is a parameter
        theta0 = head_parameters(net, head, bias)  # checks the head
        if basis is None:
            distribution = parse_distribution(sampling) if isinstance(sampling, str) else sampling
            basis = compute_space_basis(net, head, k, distribution, n, seed, bias, shape)
        else:
            require_same_trunk(basis.trunk, net)
        if basis.basis.shape[0] != len(theta0):
            raise GenieInputError(
                f"the space's basis has {basis.basis.shape[0]} rows, the head has {len(theta0)} parameters "
                f"(feature dimension {feature_dim(net, False)}{' + 1 bias' if bias else ''})"
            )
        self.net = net
        self.head = head
        self.spec = basis
        self.register_buffer("theta0", torch.from_numpy(theta0))
        self.register_buffer("B", torch.from_numpy(np.ascontiguousarray(basis.basis)))
        self._meshers: dict[int, NarrowBandMesher] = {}
        self._bounds: dict[tuple[float, int, int], NDArray[np.float64]] = {}

    # --- what the space is -------------------------------------------------------------------

    @property
    def k(self) -> int:
        """The number of design coordinates."""
        return self.spec.k

    @property
    def bias(self) -> bool:
        """Whether the bias is one of the parameters."""
        return self.spec.bias

    @property
    def eigenvalues(self) -> NDArray[np.float64]:
        """(D,) the Gram's spectrum, descending (unnormalized, H^T H)."""
        return self.spec.eigenvalues

    @property
    def explained_fraction(self) -> float:
        """The share of the head's own weights in the top-k modes, ||V_k V_k^T theta0||^2 / ||theta0||^2."""
        return self.spec.head_explained_fraction

    @property
    def spectrum_fraction(self) -> float:
        """The share of the Gram's trace in the top-k modes."""
        return self.spec.spectrum_fraction

    # --- evaluation ---------------------------------------------------------------------------

    def check_coordinates(self, c: ArrayLike) -> NDArray[np.float64]:
        """Return c as a finite float64 (k,) or (m, k) array, or raise GenieInputError."""
        arr = np.asarray(c, dtype=np.float64)
        if arr.ndim not in (1, 2) or arr.shape[-1] != self.k:
            raise GenieInputError(f"design coordinates must have shape ({self.k},) or (m, {self.k}), got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise GenieInputError("design coordinates hold NaN or Inf values")
        return arr

    def parameters_of(self, c: ArrayLike) -> NDArray[np.float64]:
        """Return the head's parameters theta0 + B c (D,) for coordinates c (k,)."""
        arr = self.check_coordinates(c)
        if arr.ndim != 1:
            raise GenieInputError(f"one design at a time: c must have shape ({self.k},), got {arr.shape}")
        return self.spec.basis @ arr + self.theta0.cpu().numpy()

    def forward(self, x: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
        """Return f(x; c): (n,) for c (k,), (m, n) for c (m, k); differentiable in x (n, 3) and in c.

        The trunk runs in its own dtype; the last layer and everything after it in float64.
        """
        h = self.net.features(x).double()
        if self.bias:
            h = torch.cat([h, torch.ones(len(h), 1, dtype=h.dtype, device=h.device)], dim=1)
        c = c.to(dtype=torch.float64, device=h.device)
        f0 = h @ self.theta0
        return f0 + (c @ self.B.T) @ h.T if c.ndim == 2 else f0 + h @ (self.B @ c)

    def field_basis(self, X: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return (f0 (n,), P (n, k)) at points X (n, 3): f(X; c) = f0 + P c exactly, for every c.

        Features are evaluated in chunks, so memory stays O(chunk x D) for any n.
        """
        P_in = np.asarray(X, dtype=np.float64)
        if P_in.ndim != 2 or P_in.shape[1] != 3:
            raise GenieInputError(f"points must have shape (n, 3), got {P_in.shape}")
        theta0 = self.theta0.cpu().numpy()
        f0 = np.empty(len(P_in))
        P = np.empty((len(P_in), self.k))
        for start in range(0, len(P_in), FIELD_CHUNK):
            H = feature_matrix(self.net, P_in[start : start + FIELD_CHUNK], self.bias)
            f0[start : start + len(H)] = H @ theta0
            P[start : start + len(H)] = H @ self.spec.basis
        return f0, P

    # --- outputs ------------------------------------------------------------------------------

    def mesher(self, resolution: int = 128) -> NarrowBandMesher:
        """Return the space's narrow-band mesher at ``resolution`` (made once, its band cached between calls)."""
        if resolution not in self._meshers:
            mesher = NarrowBandMesher(self.net, resolution, bias=self.bias)
            mesher.set_basis(np.column_stack([self.theta0.cpu().numpy(), self.spec.basis]))
            self._meshers[resolution] = mesher
        return self._meshers[resolution]

    def mesh(self, c: ArrayLike, resolution: int = 128) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """Return (V, F) of the zero level set of f(.; c), in the normalized frame, by the narrow-band mesher."""
        return self.mesher(resolution).mesh(self.parameters_of(c))

    def edited_model(self, c: ArrayLike) -> Any:
        """Return a copy of the model whose head holds theta0 + B c (every other head and the trunk bit-identical)."""
        theta = self.parameters_of(c)
        return edited_copy(self.net, self.head, theta - self.theta0.cpu().numpy(), self.bias)  # type: ignore[type-var]

    def checkpoint(self, c: ArrayLike) -> Checkpoint:
        """Return a checkpoint of the design c, with the space's record appended to its edits."""
        arr = self.check_coordinates(c)
        record = edit_record(
            tool="design space",
            head=self.head,
            target=f"design space coordinates c ({self.k} modes)",
            sampling=self.spec.sampling,
            n=self.spec.num_points,
            seed=self.spec.seed,
            bias=self.bias,
            design_space={"k": self.k, "c": arr.tolist()},
        )
        return checkpoint_with_edits(self.edited_model(arr), [record], self.source)

    def bounds(
        self, amplitude: float = BOUNDS_AMPLITUDE, resolution: int = BOUNDS_RESOLUTION, halvings: int = 4
    ) -> NDArray[np.float64]:
        """Return (k, 2) [low, high] per coordinate: the surface stays in one piece along each axis of c.

        For each mode j and each sign, the search of ``study modes``
        (:func:`genie_inr.mesh.largest_clean_step`) starts at ``amplitude`` and halves it, up to
        ``halvings`` times, while the mesh of c = +-a e_j at ``resolution`` has more connected
        pieces than c = 0's; a side where even the last halving breaks gets 0. The box is checked
        one axis at a time: a combination of several coordinates near their bounds is not.
        """
        if not (np.isfinite(amplitude) and amplitude > 0):
            raise GenieInputError(f"the bounds' start amplitude must be positive, got {amplitude}")
        key = (float(amplitude), int(resolution), int(halvings))
        if key not in self._bounds:
            mesher = self.mesher(resolution)
            theta0 = self.theta0.cpu().numpy()
            V0, F0 = mesher.mesh(theta0)
            base = connected_pieces(V0, F0)
            out = np.zeros((self.k, 2))
            for j in range(self.k):
                for side, sign in ((1, 1.0), (0, -1.0)):
                    step = largest_clean_step(
                        mesher.mesh, theta0, sign * self.spec.basis[:, j], 1.0, amplitude, base, halvings
                    )
                    out[j, side] = sign * step.amplitude if step.clean else 0.0
            self._bounds[key] = out
        return self._bounds[key].copy()
