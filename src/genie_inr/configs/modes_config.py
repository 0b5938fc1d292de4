"""The settings of ``genie-inr modes``: the Gram's spectrum, and a picture of some modes."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.sampling_options import SamplingOptions
from genie_inr.configs.shared_options import DeviceOption, HeadOption, JsonOption, ModelOption, UpOption
from genie_inr.mesh.defaults import MODE_AMPLITUDE


@dataclass(frozen=True, kw_only=True)
class ModesConfig(ModelOption, SamplingOptions, UpOption, HeadOption, DeviceOption, JsonOption):
    """Which Gram to build, what of its spectrum to report, and which modes to draw."""

    num_modes: int = 20
    """Top modes to report."""
    normalize: bool = False
    """Divide G by N (eigenvalues become mean squares)."""
    render: str | None = None
    """Also draw the base shape deformed along some modes."""
    modes: str = "0,1,2"
    """Mode indices to draw with --render."""
    amplitude: float = MODE_AMPLITUDE
    """Largest rms normal displacement of the surface for --render, SDF units; halved per mode (up to
    {mesh.HALVINGS} times) until the surface stays in as many pieces as before, as in `study modes`."""
    resolution: int = 96
    """Grid resolution for --render."""
    up: str = UpOption.up
    """Axis drawn pointing up in --render."""
    head: int = HeadOption.head
    """Head whose surface is sampled and drawn."""
