"""One config resolver: preset x architecture gives the documented networks and learning rates."""

from __future__ import annotations

import pytest

from genie_inr.errors import GenieInputError
from genie_inr.model import DeepSDFConfig, ReluPEConfig, SirenConfig
from genie_inr.training import PRESETS, preset_config, resolve_fit_config

#: The learning rates the docs give: SIREN's preset rate, and the ReLU networks' larger step.
DOCUMENTED_LR = {
    ("test", "siren"): 5e-4,
    ("quick", "siren"): 1e-4,
    ("paper", "siren"): 1e-4,
    ("test", "relu-pe"): 3e-3,
    ("quick", "relu-pe"): 1e-3,
    ("paper", "relu-pe"): 5e-4,
    ("test", "deepsdf"): 3e-3,
    ("quick", "deepsdf"): 1e-3,
    ("paper", "deepsdf"): 5e-4,
}


@pytest.mark.parametrize(("preset", "arch"), sorted(DOCUMENTED_LR))
def test_each_preset_and_architecture_gets_its_documented_learning_rate(preset, arch):
    config = resolve_fit_config(preset, arch)
    assert config.lr == DOCUMENTED_LR[preset, arch]
    assert config.architecture.name == arch
    siren = PRESETS[preset].config.architecture
    assert (config.architecture.hidden_dim, config.architecture.hidden_layers) == (
        siren.hidden_dim,
        siren.hidden_layers,
    )
    # Everything but the network and its step is the preset's.
    for name in ("steps", "batch_size", "num_points", "sampling", "lr_schedule", "seed"):
        assert getattr(config, name) == getattr(PRESETS[preset].config, name)


def test_siren_is_the_preset_itself_and_relu_pe_keeps_its_skip_layers():
    for name, preset in PRESETS.items():
        assert resolve_fit_config(name) == preset.config
        assert resolve_fit_config(name, "relu-pe").architecture.skip_in == preset.config.architecture.skip_in
    assert isinstance(resolve_fit_config("quick", "deepsdf").architecture, DeepSDFConfig)


def test_overrides_reach_the_fit_and_the_architecture_and_none_is_ignored():
    config = resolve_fit_config(
        "test", "relu-pe", {"steps": 7, "lr": 0.5, "seed": 3, "num_frequencies": 2, "batch_size": None}
    )
    assert (config.steps, config.lr, config.seed) == (7, 0.5, 3)
    assert config.batch_size == PRESETS["test"].config.batch_size
    assert config.architecture == ReluPEConfig(hidden_dim=64, hidden_layers=4, skip_in=(2,), num_frequencies=2)
    assert resolve_fit_config("test", "siren", {"w0": 20.0}).architecture == SirenConfig(
        hidden_dim=64, hidden_layers=4, skip_in=(2,), w0=20.0, w0_hidden=15.0
    )


@pytest.mark.parametrize(
    ("preset", "arch", "overrides", "message"),
    [
        ("fast", "siren", {}, "unknown preset 'fast'"),
        ("test", "nerf", {}, "unknown architecture 'nerf'"),
        ("test", "siren", {"latent_dim": 4}, "bad siren architecture"),
        ("test", "siren", {"steps": 0}, "must be positive"),
    ],
)
def test_bad_settings_are_input_errors(preset, arch, overrides, message):
    with pytest.raises(GenieInputError, match=message):
        resolve_fit_config(preset, arch, overrides)


def test_preset_config_still_works_for_one_release_and_says_so():
    with pytest.warns(DeprecationWarning, match="resolve_fit_config"):
        config = preset_config("test", steps=5)
    assert config == resolve_fit_config("test", overrides={"steps": 5})
