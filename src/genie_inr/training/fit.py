"""Fitting SDF heads of any built-in architecture to signed distance samples (MSE, Adam, seeded)."""

from __future__ import annotations

import hashlib
import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import torch
from torch import nn
from torch.distributed import DistBackendError
from torch.nn.parallel import DistributedDataParallel
from tqdm.auto import tqdm

from genie_inr.devices import compute_device
from genie_inr.distributed import PeerLostError, ProcessGroup, current_group
from genie_inr.errors import GenieInputError
from genie_inr.model import LastLayerModel, build_model
from genie_inr.sampling import parse_distribution, sample_points
from genie_inr.shapes import Shape
from genie_inr.training.config import FitConfig

log = logging.getLogger(__name__)


@dataclass
class FitResult:
    """A trained model and how training went."""

    model: LastLayerModel
    """The trained network, one head per shape."""
    losses: list[float]
    """Training loss (summed per-head MSE, plus the eikonal term) at each step."""
    seconds: float
    """Wall time of the optimization loop, without sampling."""
    sampling_seconds: float
    """Wall time spent drawing training points and their ground-truth SDFs."""

    @property
    def final_loss(self) -> float:
        """Mean loss over the last 1% of steps (at least one)."""
        tail = max(1, len(self.losses) // 100)
        return float(np.mean(self.losses[-tail:]))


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
) -> FitResult:
    """Fit one head per shape on a shared trunk, minimizing the summed per-head MSE.

    Parameters
    ----------
    shapes : the target shapes, all in one normalized frame; head k fits shapes[k].
    config : training configuration; its architecture (siren, relu-pe or deepsdf, whose latent code is
        learned too) has its ``out_dim`` set to len(shapes).
    device : torch device for training.
    progress : show a tqdm progress bar with the loss (on rank 0 only).
    group : the ``torchrun`` process group (default: :func:`genie_inr.distributed.current_group`). With
        W > 1 ranks the model is trained with DistributedDataParallel: ``config.batch_size`` is the global
        batch, each rank draws its batch_size / W points per step from its own seeded stream over the same
        training set, and DDP averages the gradients, so each step follows the gradient of the global
        batch's loss. Every rank must be given the same training set (checked before training).

    Returns
    -------
    FitResult with the trained model (left on ``device``) and the loss history (the mean over the ranks).
    """
    if not shapes:
        raise GenieInputError("fit needs at least one shape")
    group = current_group() if group is None else group
    device = compute_device(device)
    local_batch = _local_batch_size(config.batch_size, group)
    t0 = time.perf_counter()
    X, Y = training_samples(shapes, config)
    sampling_seconds = time.perf_counter() - t0
    _check_same_training_set(X, Y, group)

    arch = replace(config.architecture, out_dim=len(shapes))
    with torch.random.fork_rng(devices=[device] if device.type == "cuda" else []):
        torch.manual_seed(config.seed)
        model = build_model(arch).to(device)
    trained: nn.Module = model
    if group.distributed:
        trained = DistributedDataParallel(model, device_ids=[device.index] if device.type == "cuda" else None)
    Xt = torch.from_numpy(X.astype(np.float32)).to(device)
    Yt = torch.from_numpy(Y.astype(np.float32)).to(device)
    generator = torch.Generator(device="cpu").manual_seed(_batch_seed(config.seed, group))
    optimizer = torch.optim.Adam(model.parameters(), lr=config.lr)

    losses: list[float] = []
    t1 = time.perf_counter()
    bar = tqdm(
        range(config.steps), desc="fit", disable=not (progress and group.is_main), dynamic_ncols=True, mininterval=0.5
    )
    try:
        for step in bar:
            for param_group in optimizer.param_groups:
                param_group["lr"] = config.learning_rate(step)
            idx = torch.randint(len(Xt), (min(local_batch, len(Xt)),), generator=generator).to(device)
            xb, yb = Xt[idx], Yt[idx]
            loss = _loss(trained, xb, yb, config.eikonal_weight)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            value = float(loss.detach())
            if not np.isfinite(value):
                raise RuntimeError(f"training diverged at step {step} (loss {value}); lower the learning rate")
            losses.append(value)
            if step % 50 == 0:
                bar.set_postfix(loss=f"{value:.3e}")
    except (RuntimeError, DistBackendError) as exc:
        if group.distributed and not str(exc).startswith("training diverged"):
            raise PeerLostError.during("training", group.rank, exc) from exc
        raise
    seconds = time.perf_counter() - t1
    if group.distributed:
        losses = (group.sum(np.asarray(losses)) / group.world_size).tolist()
    model.eval()
    log.info("fit: %d steps in %.1f s, final loss %.3e", config.steps, seconds, losses[-1])
    return FitResult(model=model, losses=losses, seconds=seconds, sampling_seconds=sampling_seconds)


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


def _loss(model: nn.Module, xb: torch.Tensor, yb: torch.Tensor, eikonal_weight: float) -> torch.Tensor:
    if eikonal_weight <= 0.0:
        return ((model(xb) - yb) ** 2).mean(dim=0).sum()
    xb = xb.detach().requires_grad_(True)
    pred = model(xb)
    loss = ((pred - yb) ** 2).mean(dim=0).sum()
    for k in range(pred.shape[1]):
        (grad,) = torch.autograd.grad(pred[:, k].sum(), xb, create_graph=True)
        loss = loss + eikonal_weight * ((grad.norm(dim=1) - 1.0) ** 2).mean()
    return loss
