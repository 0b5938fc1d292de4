"""Which architecture is most editable? SIREN, relu-pe and DeepSDF at a matched parameter budget.

For each architecture: fit the same shape with the same training points and steps, then on the
same edit samples measure the fit, the Gram spectrum, and the same in-span and out-of-span edits:

- in span (realizable by construction): modes 1, 3 and 6 of the model's own Gram with amplitudes
  0.01, -0.008, 0.008 (SDF units, rms over the samples), and a uniform offset of the SDF by -0.02
  (an inflation, in span through the bias column);
- out of span (mesh targets, the same for every model): the shape squeezed to 90% of its height,
  moved by 0.05 along x, and scaled by 1.1 about the origin.

An in-span edit's target mesh is the zero level set of the exact target parameters; an
out-of-span edit's is the transformed reference mesh. Each edit reports eta, the relative
residual, eta of the deformation alone, and the Chamfer distance of the edited mesh to the target.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass

import numpy as np
import torch
from numpy.typing import NDArray

from genie_inr.edit import EditResult, EditSession, mode_parameters, mode_target, shape_target
from genie_inr.errors import GenieInputError
from genie_inr.mesh import GridFeatures, grid_features
from genie_inr.metrics import surface_distances
from genie_inr.model import (
    ARCHITECTURES,
    ArchitectureConfig,
    architecture_config,
    build_model,
    head_parameters,
    parameter_count,
)
from genie_inr.sampling import EDIT_SAMPLING, parse_distribution, sample_points
from genie_inr.shapes import Shape, make_shape
from genie_inr.studies.scales import ARCHITECTURE_SCALES, ArchitectureScale
from genie_inr.training import FitConfig, FitResult, fit_sdf

log = logging.getLogger(__name__)

IN_SPAN_MODES = {1: 0.01, 3: -0.008, 6: 0.008}
OFFSET = -0.02
SQUEEZE = (1.0, 0.9, 1.0)
SHIFT = (0.05, 0.0, 0.0)
SCALE = 1.1
#: Eigenvalues above this fraction of lambda_1 count towards the numerical rank (dead ReLUs give zeros).
NUMERICAL_RANK_TOLERANCE = 1e-12


@dataclass(frozen=True)
class ArchitectureEdit:
    """One edit on one architecture."""

    name: str
    in_span: bool
    eta: float
    relative_residual: float
    eta_deformation: float | None
    chamfer_to_target: float
    unedited_chamfer_to_target: float
    update_relative: float
    """||dtheta|| / ||theta_head||: how far the edit moves the last layer."""
    seconds_solve: float


@dataclass(frozen=True)
class ArchitectureResult:
    """Everything measured for one architecture."""

    architecture: dict[str, object]
    parameters: int
    learning_rate: float
    fit_seconds: float
    final_loss: float
    fit_chamfer: float
    eigenvalues: NDArray[np.float64]
    """Descending eigenvalues of the (unnormalized) Gram on the edit samples, with the bias column."""
    seconds_setup: float
    """Features, Gram and eigendecomposition of the edit session: the cost shared by every edit."""
    edits: list[ArchitectureEdit]

    @property
    def name(self) -> str:
        return str(self.architecture["name"])

    @property
    def spectrum(self) -> dict[str, float]:
        """Decay of the normalized spectrum lambda_k / lambda_1."""
        lam = np.clip(self.eigenvalues, 0.0, None)
        p = lam / lam.sum()
        nonzero = p[p > 0]
        cumulative = np.cumsum(p)
        return {
            "dim": int(len(lam)),
            "modes_for_99_percent": int(np.searchsorted(cumulative, 0.99) + 1),
            "modes_for_99.9_percent": int(np.searchsorted(cumulative, 0.999) + 1),
            "effective_rank": float(np.exp(-np.sum(nonzero * np.log(nonzero)))),
            "numerical_rank": int(np.sum(lam > NUMERICAL_RANK_TOLERANCE * lam[0])),
            "lambda_10_over_lambda_1": float(lam[min(9, len(lam) - 1)] / lam[0]),
            "lambda_min_over_lambda_1": float(lam[-1] / lam[0]),
        }

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-ready dict."""
        return {
            "architecture": self.architecture,
            "parameters": self.parameters,
            "learning_rate": self.learning_rate,
            "fit_seconds": self.fit_seconds,
            "final_loss": self.final_loss,
            "fit_chamfer": self.fit_chamfer,
            "spectrum": self.spectrum,
            "eigenvalues": [float(v) for v in self.eigenvalues],
            "seconds_setup": self.seconds_setup,
            "edits": [asdict(e) for e in self.edits],
        }


def matched_architecture(name: str, budget: int, hidden_layers: int, **fields: object) -> ArchitectureConfig:
    """Return architecture ``name`` at depth ``hidden_layers`` whose width comes nearest ``budget`` parameters."""
    if hidden_layers < 1 or budget < 1:
        raise GenieInputError("the depth and the parameter budget must be positive")
    skip = {"skip_in": (hidden_layers // 2,) if hidden_layers > 1 else ()} if name == "siren" else {}

    def count(width: int) -> int:
        with torch.random.fork_rng():
            return parameter_count(
                build_model(architecture_config(name, hidden_dim=width, hidden_layers=hidden_layers, **skip, **fields))
            )

    low, high = 1, 2
    while count(high) < budget:
        low, high = high, high * 2
    while high - low > 1:  # parameter count grows with width
        mid = (low + high) // 2
        low, high = (mid, high) if count(mid) < budget else (low, mid)
    width = low if budget - count(low) <= count(high) - budget else high
    return architecture_config(name, hidden_dim=width, hidden_layers=hidden_layers, **skip, **fields)


def _transformed(shape: Shape, name: str, transform: Callable[[NDArray[np.float64]], NDArray[np.float64]]) -> Shape:
    return Shape(f"{shape.name} {name}", transform(shape.V), shape.F, shape.normalization)


def _out_of_span_targets() -> list[tuple[str, Callable[[NDArray[np.float64]], NDArray[np.float64]]]]:
    return [
        ("squeeze y 0.9", lambda V: V * np.asarray(SQUEEZE)),
        ("shift x 0.05", lambda V: V + np.asarray(SHIFT)),
        ("scale 1.1", lambda V: V * SCALE),
    ]


def run_architecture_study(
    shape_name: str = "bunny",
    scale: ArchitectureScale | str = "quick",
    architectures: Sequence[str] = tuple(ARCHITECTURES),
    device: str | torch.device = "cpu",
    seed: int = 0,
    progress: bool = False,
) -> tuple[list[ArchitectureResult], dict[str, object]]:
    """Fit ``shape_name`` with each architecture at a matched budget and measure fit, spectrum and edits.

    Returns
    -------
    results : one :class:`ArchitectureResult` per architecture, in the order given.
    setup : the resolved study configuration (scale, shapes, edits), JSON-ready.
    """
    scale = _resolve_scale(scale, architectures)
    inputs = _study_inputs(shape_name, scale, seed)
    results = [_study_architecture(name, inputs, scale, device, seed, progress) for name in architectures]
    return results, _study_setup(inputs, scale, architectures, seed, device)


def _resolve_scale(scale: ArchitectureScale | str, architectures: Sequence[str]) -> ArchitectureScale:
    """Return the scale (looked up by name), refusing unknown scales and architectures."""
    if isinstance(scale, str):
        if scale not in ARCHITECTURE_SCALES:
            raise GenieInputError(f"unknown study scale '{scale}': use one of {', '.join(ARCHITECTURE_SCALES)}")
        scale = ARCHITECTURE_SCALES[scale]
    for name in architectures:
        if name not in ARCHITECTURES:
            raise GenieInputError(f"unknown architecture '{name}': use one of {', '.join(ARCHITECTURES)}")
    return scale


@dataclass(frozen=True)
class _StudyInputs:
    """What every architecture is fitted to and edited from: the shape, the edit samples and the targets."""

    shape_name: str
    shape: Shape
    reference: Shape
    """The shape the fit and the edits are measured against."""
    X: NDArray[np.float64]
    """(N, 3) edit samples."""
    base_sdf: NDArray[np.float64]
    """(N,) the shape's SDF at X."""
    targets: list[tuple[str, Shape, Shape]]
    """Out-of-span targets: (name, transformed shape, transformed reference)."""
    target_sdf: dict[str, NDArray[np.float64]]
    """Name -> (N,) the transformed shape's SDF at X."""


def _study_inputs(shape_name: str, scale: ArchitectureScale, seed: int) -> _StudyInputs:
    """Make the shape, its reference, the edit samples X and the out-of-span targets with their SDF at X."""
    shape = make_shape(shape_name)
    # The open bunny scan trains (winding-number sign) but is measured against its closed copy.
    reference = make_shape("bunny-closed") if shape_name == "bunny" else shape
    X = sample_points(shape, parse_distribution(EDIT_SAMPLING), scale.edit_samples, seed)
    base_sdf = shape.signed_distance(X)
    targets = [(n, _transformed(shape, n, t), _transformed(reference, n, t)) for n, t in _out_of_span_targets()]
    target_sdf = {n: s.signed_distance(X) for n, s, _ in targets}
    return _StudyInputs(shape_name, shape, reference, X, base_sdf, targets, target_sdf)


def _study_architecture(
    name: str,
    inputs: _StudyInputs,
    scale: ArchitectureScale,
    device: str | torch.device,
    seed: int,
    progress: bool,
) -> ArchitectureResult:
    """Fit architecture ``name`` at the scale's budget; measure its fit, its spectrum and every edit."""
    arch, lr, fit = _fit_architecture(name, inputs.shape, scale, device, seed, progress)
    model = fit.model.cpu()
    grid = grid_features(model, scale.resolution)
    theta = head_parameters(model, 0)
    base_mesh = grid.mesh(theta)
    reference = inputs.reference
    fit_cd = surface_distances(reference.V, reference.F, *base_mesh, n=scale.metric_samples, seed=seed).chamfer

    session = EditSession(model, inputs.X)
    g = session.gram
    seconds_setup = g.seconds_features + g.seconds_gram + session.seconds_factorization
    editable = _EditableModel(session, grid, theta, base_mesh, scale, seed)
    edits = _in_span_edits(editable) + _out_of_span_edits(editable, inputs)
    return ArchitectureResult(
        architecture=arch.to_dict(),
        parameters=parameter_count(model),
        learning_rate=lr,
        fit_seconds=fit.seconds,
        final_loss=fit.final_loss,
        fit_chamfer=fit_cd,
        eigenvalues=session.modes.eigenvalues.copy(),
        seconds_setup=seconds_setup,
        edits=edits,
    )


def _fit_architecture(
    name: str, shape: Shape, scale: ArchitectureScale, device: str | torch.device, seed: int, progress: bool
) -> tuple[ArchitectureConfig, float, FitResult]:
    """Fit ``shape`` with architecture ``name`` at the scale's budget; return (architecture, learning rate, fit)."""
    extra: dict[str, object] = {"w0": scale.siren_w0, "w0_hidden": scale.siren_w0} if name == "siren" else {}
    if name == "deepsdf":
        extra["latent_dim"] = 8
    arch = matched_architecture(name, scale.parameter_budget, scale.hidden_layers, **extra)
    lr = scale.learning_rates.get(name, 1e-3)
    config = FitConfig(
        steps=scale.steps,
        batch_size=scale.batch_size,
        num_points=scale.num_points,
        lr=lr,
        seed=seed,
        architecture=arch,
    )
    log.info("study: fitting %s (%s)", name, arch)
    return arch, lr, fit_sdf([shape], config, device=device, progress=progress)


@dataclass(frozen=True)
class _EditableModel:
    """A fitted architecture ready to edit: its edit session on X, grid features and unedited mesh."""

    session: EditSession
    grid: GridFeatures
    theta: NDArray[np.float64]
    """Head 0's last-layer parameters."""
    base_mesh: tuple[NDArray[np.float64], NDArray[np.int64]]
    scale: ArchitectureScale
    seed: int

    def outcome(
        self, name: str, in_span: bool, result: EditResult, target_mesh: tuple[NDArray[np.float64], NDArray[np.int64]]
    ) -> ArchitectureEdit:
        """Mesh the edit ``result`` and measure it against ``target_mesh``."""
        edit_mesh = self.grid.mesh(self.theta + result.delta)
        return _outcome(name, in_span, result, edit_mesh, target_mesh, self.base_mesh, self.scale, self.seed)


def _in_span_edits(model: _EditableModel) -> list[ArchitectureEdit]:
    """Edit toward modes 1, 3 and 6 and toward a uniform offset; each target mesh is that of the exact parameters."""
    edits = []
    session = model.session
    modes = session.modes
    in_span = {
        "modes 1,3,6": mode_parameters(modes, IN_SPAN_MODES),
        f"offset {OFFSET:g}": np.eye(modes.dim)[-1] * OFFSET,
    }
    for edit_name, delta_true in in_span.items():
        y = mode_target(session.H, modes, IN_SPAN_MODES) if edit_name.startswith("modes") else session.H @ delta_true
        result = session.solve(y, head=0)
        target_mesh = model.grid.mesh(model.theta + delta_true)
        edits.append(model.outcome(edit_name, True, result, target_mesh))
    return edits


def _out_of_span_edits(model: _EditableModel, inputs: _StudyInputs) -> list[ArchitectureEdit]:
    """Edit toward the transformed shapes' SDF; each target mesh is the transformed reference mesh."""
    edits = []
    f0 = model.session.head_output(0)
    for edit_name, _, target_ref in inputs.targets:
        y_def = shape_target(inputs.target_sdf[edit_name], inputs.X, inputs.base_sdf)
        result = model.session.solve(
            shape_target(inputs.target_sdf[edit_name], inputs.X, f0), head=0, y_deformation=y_def
        )
        edits.append(model.outcome(edit_name, False, result, (target_ref.V, target_ref.F)))
    return edits


def _study_setup(
    inputs: _StudyInputs,
    scale: ArchitectureScale,
    architectures: Sequence[str],
    seed: int,
    device: str | torch.device,
) -> dict[str, object]:
    """Return the resolved study configuration (scale, shapes, edits), JSON-ready."""
    return {
        "shape": inputs.shape_name,
        "reference": inputs.reference.name,
        "scale": asdict(scale),
        "architectures": list(architectures),
        "seed": seed,
        "device": str(device),
        "edit_sampling": EDIT_SAMPLING,
        "in_span_edits": {"modes": {str(k): v for k, v in IN_SPAN_MODES.items()}, "offset": OFFSET},
        "out_of_span_edits": {"squeeze": list(SQUEEZE), "shift": list(SHIFT), "scale": SCALE},
        "torch": torch.__version__,
    }


def _outcome(
    name: str,
    in_span: bool,
    result: EditResult,
    edit_mesh: tuple[NDArray[np.float64], NDArray[np.int64]],
    target_mesh: tuple[NDArray[np.float64], NDArray[np.int64]],
    base_mesh: tuple[NDArray[np.float64], NDArray[np.int64]],
    scale: ArchitectureScale,
    seed: int,
) -> ArchitectureEdit:
    d = result.diagnostics
    n = scale.metric_samples
    return ArchitectureEdit(
        name=name,
        in_span=in_span,
        eta=d.eta,
        relative_residual=d.relative_residual,
        eta_deformation=d.eta_deformation,
        chamfer_to_target=surface_distances(*target_mesh, *edit_mesh, n=n, seed=seed).chamfer,
        unedited_chamfer_to_target=surface_distances(*target_mesh, *base_mesh, n=n, seed=seed).chamfer,
        update_relative=d.update_relative,
        seconds_solve=d.seconds_solve,
    )
