"""How much memory a fit needs: the training set, the network with Adam's state, and one step's activations.

Autograd keeps every layer's activations of a batch until the backward pass, so a step's memory grows
with batch x width x depth, and with the widest input a layer reads: a DeepSDF decoder's input is its
latent code concatenated to each point, ``latent_dim + 3`` floats a point, kept for the first layer and
again for the skip layer. :func:`training_step_bytes` counts float32 values a point, per architecture:

- siren: per sine layer its scaled pre-activation and its output, and the linear layer's output in
  between (3 widths); the skip layer's concatenated and rescaled input (2 x (width + 3));
- relu-pe: per ReLU layer its output and the linear output (2 widths); the encoding and its parts
  (3 x (1 + 3 L)) and the skip layer's concatenated input (2 x (width + encoding));
- deepsdf: per layer 2 widths; the decoder input and its gradient (2 x (latent + 3)); the skip layer's
  concatenated input (2 x (width + latent + 3)).

The counts are meant as upper bounds of one step's peak resident memory on the CPU. The eikonal term
differentiates through the graph (``create_graph``), which keeps more than twice as much: it counts 3x.
"""

from __future__ import annotations

from dataclasses import replace

import torch

from genie_inr.model import DeepSDFConfig, ReluPEConfig, SirenConfig, build_model, parameter_count
from genie_inr.training.config import FitConfig

#: Bytes of a float32 value.
FLOAT32 = 4
#: Factor on the activations when the eikonal term differentiates through them (it keeps more than twice as much).
EIKONAL_FACTOR = 3
#: Bytes per parameter while training: the weight, its gradient and Adam's two moments, float32.
PARAMETER_BYTES = 4 * FLOAT32
#: Bytes per training point held for the whole fit: float64 points and targets while they are drawn, float32
#: copies on the device (3 coordinates and one target a head), and the drawing's temporaries (counted 2x).
TRAINING_POINT_BYTES = 2 * (8 + 4)


def activation_floats_per_point(config: FitConfig) -> int:
    """Return the float32 values one training point keeps for the backward pass (module docstring), eikonal included."""
    arch = config.architecture
    width, layers, heads = arch.hidden_dim, arch.hidden_layers, arch.out_dim
    if isinstance(arch, SirenConfig):
        floats = layers * 3 * width + len(arch.skip_in) * 2 * (width + arch.in_dim)
    elif isinstance(arch, ReluPEConfig):
        encoding = arch.encoding_dim
        floats = layers * 2 * width + len(arch.skips) * 2 * (width + encoding)
        floats += arch.in_dim * (1 + 3 * arch.num_frequencies) + encoding
    elif isinstance(arch, DeepSDFConfig):
        decoder_input = arch.input_dim
        floats = layers * 2 * width + 2 * decoder_input + len(arch.skips) * 2 * (width + decoder_input)
    else:  # not a built-in architecture: count it like the widest built-in
        floats = layers * 3 * width
    floats += arch.in_dim + 3 * heads  # the batch's points, targets, predictions and residuals
    return floats * (EIKONAL_FACTOR if config.eikonal_weight > 0.0 else 1)


def step_batch(config: FitConfig, world_size: int = 1) -> int:
    """Return the points of one rank's widest training step: its share of the batch, at most the training set."""
    widest = max(config.batch_size, config.coarse_batch_size)
    return min(max(1, widest // max(1, world_size)), config.num_points)


def solve_bytes(config: FitConfig, world_size: int = 1, heads: int = 1) -> int:
    """Return the bytes of one closed-form solve of the last layer (``config.solve_points``), or 0 without solves.

    A rank's share of the points keeps its float32 features and their float64 copy with the bias column;
    the Gram and the right-hand sides are (D + 1) x (D + 1 + K) float64 values.
    """
    if config.solve_points <= 0:
        return 0
    width = config.architecture.hidden_dim
    points = max(1, config.solve_points // max(1, world_size))
    return points * (width * FLOAT32 + (width + 1) * 8) + (width + 1) * (width + 1 + heads) * 8


def training_step_bytes(config: FitConfig, world_size: int = 1, heads: int | None = None) -> int:
    """Return the memory estimate of fitting with ``config``: training set, parameters with Adam's state, one step.

    Parameters
    ----------
    config : the training configuration (batch size, training-set size, architecture, eikonal weight).
    world_size : ranks the batch is split over (each holds its share of the batch and the whole training set).
    heads : the number of heads (shapes) fitted; default the architecture's ``out_dim``.

    Returns
    -------
    int
        Bytes: ``num_points x TRAINING_POINT_BYTES x (3 + heads)``, ``parameters x PARAMETER_BYTES`` (the
        network is built on torch's ``meta`` device to count them, allocating nothing), and the larger of
        ``step_batch x activation_floats_per_point x 4`` (plus the batch's float64 features with the
        closed-form last layer) and :func:`solve_bytes` (a solve runs between steps, not during one).

    Examples
    --------
    >>> from genie_inr.training import resolve_fit_config
    >>> small = training_step_bytes(resolve_fit_config("test"))
    >>> huge = training_step_bytes(resolve_fit_config("quick", "deepsdf", {"latent_dim": 65536, "batch_size": 10**6}))
    >>> small < 10**8 < 10**11 < huge
    True
    """
    k = config.architecture.out_dim if heads is None else heads
    arch = replace(config.architecture, out_dim=max(1, k))
    with torch.device("meta"):
        parameters = parameter_count(build_model(arch))
    fitted = replace(config, architecture=arch)
    training_set = config.num_points * (3 + k) * TRAINING_POINT_BYTES
    batch = step_batch(config, world_size)
    activations = batch * activation_floats_per_point(fitted) * FLOAT32
    if config.last_layer == "closed-form":
        activations += batch * (config.architecture.hidden_dim + 1) * 8
    return training_set + parameters * PARAMETER_BYTES + max(activations, solve_bytes(config, world_size, k))
