"""Fitting SDF heads of any built-in architecture to signed distance samples (MSE, Adam or a closed-form last layer)."""

from __future__ import annotations

import hashlib
import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import torch
from numpy.typing import NDArray
from torch import nn
from torch.distributed import DistBackendError

from genie_inr.devices import compute_device
from genie_inr.distributed import PeerLostError, ProcessGroup, current_group
from genie_inr.errors import GenieInputError
from genie_inr.model import LastLayerModel, build_model
from genie_inr.sampling import parse_distribution, sample_points
from genie_inr.shapes import Shape
from genie_inr.training.config import FitConfig
from genie_inr.training.early_stopping import EarlyStopping
from genie_inr.training.last_layer_fit import BandSolves, ProjectedLastLayer
from genie_inr.training.progress import FitProgress
from genie_inr.training.step_forward import step_forward
from genie_inr.training.surface_error import held_out_surface_errors, held_out_surface_points

log = logging.getLogger(__name__)

#: Offset of the solves' seed from the fit's, so that their points are drawn apart from the batches.
SOLVE_STREAM = 1_000_003


@dataclass
class FitResult:
    """A trained model and how training went."""

    model: LastLayerModel
    """The trained network, one head per shape."""
    losses: list[float]
    """Training loss (summed per-head MSE, plus the eikonal term) at each step run."""
    seconds: float
    """Wall time of the optimization loop (held-out checks and the final solve included), without sampling."""
    sampling_seconds: float
    """Wall time spent drawing training points and their ground-truth SDFs."""
    surface_errors: list[tuple[int, list[float]]] = field(default_factory=list)
    """Each held-out check: (steps run, every head's held-out surface error, :mod:`surface_error`)."""
    stop_reason: str | None = None
    """Why the fit stopped before ``config.steps`` (early stopping); None when it ran them all."""
    forward: str = "eager"
    """The training forward that ran (``StepForward.description``)."""
    cpu_seconds: float = 0.0
    """CPU time of this process over the same loop as ``seconds`` (every thread's)."""
    compile_seconds: float = 0.0
    """Seconds of the first compiled step (compiling included); 0 unless ``forward="compiled"``."""

    @property
    def steps_run(self) -> int:
        """Optimizer steps taken."""
        return len(self.losses)

    @property
    def final_loss(self) -> float:
        """Mean loss over the last 1% of steps (at least one)."""
        tail = max(1, len(self.losses) // 100)
        return float(np.mean(self.losses[-tail:]))

    @property
    def final_surface_error(self) -> list[float] | None:
        """Every head's held-out surface error at the last check; None without checks."""
        return self.surface_errors[-1][1] if self.surface_errors else None

    def to_dict(self) -> dict[str, object]:
        """Return how the fit went, JSON-ready (the checkpoint's training metadata adds it to the config)."""
        return {
            "final_loss": self.final_loss,
            "seconds": self.seconds,
            "sampling_seconds": self.sampling_seconds,
            "cpu_seconds": self.cpu_seconds,
            "steps_run": self.steps_run,
            "stop_reason": self.stop_reason,
            "held_out_surface_error": self.final_surface_error,
            "surface_checks": [[step, errors] for step, errors in self.surface_errors],
            "forward": self.forward,
            "compile_seconds": self.compile_seconds,
        }


def training_samples(shapes: Sequence[Shape], config: FitConfig) -> tuple[np.ndarray, np.ndarray]:
    """Return the training set: points X (N, 3) and targets Y (N, K), one column per shape.

    The points are drawn from ``config.sampling`` around each shape in turn (N / K each), so
    every head sees points near its own surface, and every head is supervised on all points.
    """
    dist = parse_distribution(config.sampling)
    seeds = np.random.SeedSequence(config.seed).spawn(len(shapes))
    share = np.full(len(shapes), config.num_points // len(shapes))
    share[0] += config.num_points - int(share.sum())
    X = np.concatenate([sample_points(s, dist, int(k), seed) for s, k, seed in zip(shapes, share, seeds, strict=True)])
    Y = np.stack([s.signed_distance(X) for s in shapes], axis=1)
    return X, Y


def fit_sdf(
    shapes: Sequence[Shape],
    config: FitConfig,
    device: str | torch.device = "cpu",
    progress: bool = True,
    group: ProcessGroup | None = None,
    on_check: Callable[[int, float, float, LastLayerModel], None] | None = None,
) -> FitResult:
    """Fit one head per shape on a shared trunk, minimizing the summed per-head MSE.

    Each step draws a batch from the training set and takes an Adam step on the trunk, and on the last
    layer too with ``config.last_layer == "adam"``; with ``"closed-form"`` the last layer is instead every
    head's least-squares fit to the batch's SDF values, solved each step (variable projection,
    :mod:`genie_inr.training.last_layer_fit`); the eikonal term, if any, stays with Adam. With
    ``config.solve_points`` the Adam-trained last layer is replaced by its closed-form solve on fresh band
    points every ``config.solve_every`` steps, and any fit ends with one such solve. Every
    ``config.check_every`` steps the held-out surface error (:mod:`genie_inr.training.surface_error`) is
    measured, shown and, with ``config.stop_surface_error``, may stop the fit early
    (:mod:`genie_inr.training.early_stopping`). The first ``config.coarse_fraction`` of the steps draw
    ``config.coarse_batch_size`` points (when set), the rest ``config.batch_size``.

    Parameters
    ----------
    shapes : the target shapes, all in one normalized frame; head k fits shapes[k].
    config : training configuration; its architecture (siren, relu-pe or deepsdf, whose latent code is
        learned too) has its ``out_dim`` set to len(shapes).
    device : torch device for training.
    progress : show the progress line (:mod:`genie_inr.training.progress`; on rank 0 only).
    group : the ``torchrun`` process group (default: :func:`genie_inr.distributed.current_group`). With
        W > 1 ranks the model is trained with DistributedDataParallel: ``config.batch_size`` is the global
        batch, each rank draws its batch_size / W points per step from its own seeded stream over the same
        training set, and DDP averages the gradients, so each step follows the gradient of the global
        batch's loss (the closed-form last layer solves the global batch's summed normal equations). Every
        rank must be given the same training set (checked before training).
    on_check : called as ``on_check(steps_run, seconds, cpu_seconds, model)`` after every held-out check,
        with the loop's wall and CPU seconds so far; its own time is not counted (for benchmarks that keep
        intermediate models). It must leave the model unchanged.

    Returns
    -------
    FitResult with the trained model (left on ``device``) and the loss history (the mean over the ranks).
    """
    if not shapes:
        raise GenieInputError("fit needs at least one shape")
    group = current_group() if group is None else group
    device = compute_device(device)
    local_batch = _local_batch_size(config.batch_size, group)
    local_coarse = _local_batch_size(config.coarse_batch_size, group) if config.coarse_batch_size else local_batch
    t0 = time.perf_counter()
    X, Y = training_samples(shapes, config)
    held_out = held_out_surface_points(shapes, config.held_out_points, config.seed) if config.check_every else None
    sampling_seconds = time.perf_counter() - t0
    _check_same_training_set(X, Y, group)

    arch = replace(config.architecture, out_dim=len(shapes))
    with torch.random.fork_rng(devices=[device] if device.type == "cuda" else []):
        torch.manual_seed(config.seed)
        model = build_model(arch).to(device)
    forward = step_forward(model, config, group, device)
    projection = (
        ProjectedLastLayer(model.final, config.last_layer_ridge, config.last_layer_memory, group)
        if config.last_layer == "closed-form"
        else None
    )
    Xt = torch.from_numpy(X.astype(np.float32)).to(device)
    Yt = torch.from_numpy(Y.astype(np.float32)).to(device)
    held_out_t = torch.from_numpy(held_out).to(device) if held_out is not None else None
    generator = torch.Generator(device="cpu").manual_seed(_batch_seed(config.seed, group))
    optimizer = torch.optim.Adam([p for p in model.parameters() if p.requires_grad], lr=config.lr)
    stopping = EarlyStopping(config.stop_surface_error) if config.stop_surface_error > 0.0 else None
    bar = FitProgress(config.steps, progress and group.is_main, stopping.target if stopping else None, config.batch_at)
    solves = None
    if config.solve_points > 0:
        solve_generator = torch.Generator(device="cpu").manual_seed(_batch_seed(config.seed + SOLVE_STREAM, group))
        n = max(1, config.solve_points // group.world_size)
        solves = BandSolves(Xt, Yt, n, config.solve_band, config.last_layer_ridge, solve_generator, group)
    periodic = config.solve_every if solves is not None and projection is None else 0
    widest = min(max(local_batch, local_coarse), len(Xt))
    idx_buffer = torch.empty(widest, dtype=torch.int64)
    xb_buffer = torch.empty((widest, Xt.shape[1]), dtype=Xt.dtype, device=device)
    yb_buffer = torch.empty((widest, Yt.shape[1]), dtype=Yt.dtype, device=device)

    losses: list[float] = []
    checks: list[tuple[int, list[float]]] = []
    stop_reason = None
    callback_seconds = callback_cpu = 0.0
    t1, cpu1 = time.perf_counter(), time.process_time()
    try:
        for step in range(config.steps):
            for param_group in optimizer.param_groups:
                param_group["lr"] = config.learning_rate(step)
            batch = min(local_coarse if config.batch_at(step) != config.batch_size else local_batch, len(Xt))
            idx, xb, yb = idx_buffer[:batch], xb_buffer[:batch], yb_buffer[:batch]
            torch.randint(len(Xt), (batch,), generator=generator, out=idx)
            torch.index_select(Xt, 0, idx.to(device), out=xb)
            torch.index_select(Yt, 0, idx.to(device), out=yb)
            loss = _loss(forward.call, projection, xb, yb, config.eikonal_weight)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            value = float(loss.detach())
            if not np.isfinite(value):
                raise RuntimeError(f"training diverged at step {step} (loss {value}); lower the learning rate")
            losses.append(value)
            bar.step(step, value)
            if periodic and (step + 1) % periodic == 0 and step + 1 < config.steps and solves is not None:
                solves.solve(model)
            if held_out_t is not None and ((step + 1) % config.check_every == 0 or step + 1 == config.steps):
                errors = _held_out_errors(model, held_out_t, len(shapes), group)
                checks.append((step + 1, errors.tolist()))
                bar.checked(step, errors)
                if on_check is not None:
                    t_cb, cpu_cb = time.perf_counter(), time.process_time()
                    on_check(step + 1, t_cb - t1 - callback_seconds, cpu_cb - cpu1 - callback_cpu, model)
                    callback_seconds += time.perf_counter() - t_cb
                    callback_cpu += time.process_time() - cpu_cb
                stop_reason = stopping.stop_reason(errors) if stopping is not None else None
                if stop_reason is not None and step + 1 < config.steps:
                    log.info("fit: stopped after %d of %d steps: %s", step + 1, config.steps, stop_reason)
                    break
                stop_reason = None
    except (RuntimeError, DistBackendError) as exc:
        if group.distributed and not str(exc).startswith("training diverged"):
            raise PeerLostError.during("training", group.rank, exc) from exc
        raise
    finally:
        bar.close()
    model.final.requires_grad_(True)
    if solves is not None:
        solves.solve(model)
    seconds = time.perf_counter() - t1 - callback_seconds
    cpu_seconds = time.process_time() - cpu1 - callback_cpu
    if group.distributed:
        losses = (group.sum(np.asarray(losses)) / group.world_size).tolist()
    model.eval()
    log.info("fit: %d steps in %.1f s, final loss %.3e", len(losses), seconds, losses[-1])
    return FitResult(
        model=model,
        losses=losses,
        seconds=seconds,
        sampling_seconds=sampling_seconds,
        surface_errors=checks,
        stop_reason=stop_reason,
        forward=forward.description,
        cpu_seconds=cpu_seconds,
        compile_seconds=forward.compiled.compile_seconds if forward.compiled is not None else 0.0,
    )


def _local_batch_size(batch_size: int, group: ProcessGroup) -> int:
    """Return this rank's share of the global batch, which must split evenly over the ranks."""
    if batch_size % group.world_size:
        raise GenieInputError(
            f"the batch size {batch_size} does not split evenly over {group.world_size} ranks: "
            f"give a multiple of {group.world_size}"
        )
    return batch_size // group.world_size


def _batch_seed(seed: int, group: ProcessGroup) -> int:
    """Return the seed of this rank's batch stream: ``seed`` itself for a single process (as always)."""
    if not group.distributed:
        return seed
    return int(np.random.SeedSequence([seed, group.rank]).generate_state(1, dtype=np.uint64)[0] >> 1)


def _check_same_training_set(X: np.ndarray, Y: np.ndarray, group: ProcessGroup) -> None:
    """Refuse to train when the ranks drew different training sets (other shapes, seeds or settings)."""
    if not group.distributed:
        return
    digest = hashlib.sha256(np.ascontiguousarray(X).tobytes() + np.ascontiguousarray(Y).tobytes()).hexdigest()
    digests = group.gather_objects(digest)
    if len(set(digests)) > 1:
        differing = [r for r, d in enumerate(digests) if d != digests[0]]
        raise GenieInputError(
            f"the ranks were given different training data (ranks {differing} differ from rank 0): "
            "every rank must fit the same shapes with the same settings and seed"
        )


def _loss(
    forward: Callable[[torch.Tensor], torch.Tensor],
    projection: ProjectedLastLayer | None,
    xb: torch.Tensor,
    yb: torch.Tensor,
    eikonal_weight: float,
) -> torch.Tensor:
    """Return the step's loss: every head's MSE summed, plus the eikonal term (closed-form last layer solved first)."""
    if eikonal_weight > 0.0:
        xb = xb.detach().requires_grad_(True)
    out = forward(xb)
    pred = out if projection is None else projection.sdf(out, yb)
    loss = ((pred - yb) ** 2).mean(dim=0).sum()
    if eikonal_weight <= 0.0:
        return loss
    for k in range(pred.shape[1]):
        (grad,) = torch.autograd.grad(pred[:, k].sum(), xb, create_graph=True)
        loss = loss + eikonal_weight * ((grad.norm(dim=1) - 1.0) ** 2).mean()
    return loss


def _held_out_errors(model: nn.Module, points: torch.Tensor, heads: int, group: ProcessGroup) -> NDArray[np.float64]:
    """Return the held-out surface errors (K,), the ranks' mean so that every rank decides to stop alike."""
    errors = held_out_surface_errors(model, points, heads)
    return group.sum(errors) / group.world_size if group.distributed else errors
