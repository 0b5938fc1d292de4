import pytest

from genie_inr.errors import GenieInputError
from genie_inr.model import (
    ARCHITECTURES,
    DeepSDF,
    ReluPE,
    Siren,
    SirenConfig,
    architecture_config,
    architecture_from_dict,
    build_model,
    parameter_count,
)


def test_every_name_builds_its_class_and_round_trips():
    classes = {"siren": Siren, "relu-pe": ReluPE, "deepsdf": DeepSDF}
    assert set(ARCHITECTURES) == set(classes)
    for name, cls in classes.items():
        config = architecture_config(name, hidden_dim=16, hidden_layers=6, out_dim=2)
        assert type(build_model(config)) is cls
        assert architecture_from_dict(config.to_dict()) == config


def test_a_dict_without_a_name_is_a_siren():
    d = SirenConfig(hidden_dim=8).to_dict()
    del d["name"]
    assert architecture_from_dict(d) == SirenConfig(hidden_dim=8)


def test_unknown_names_and_bad_fields_are_input_errors():
    with pytest.raises(GenieInputError, match="unknown architecture 'nerf'"):
        architecture_config("nerf")
    with pytest.raises(GenieInputError, match="unknown architecture"):
        architecture_from_dict({"name": "nerf"})
    with pytest.raises(GenieInputError, match="bad relu-pe"):
        architecture_config("relu-pe", num_frequencies=-2)
    with pytest.raises(GenieInputError, match="bad siren"):
        architecture_config("siren", latent_dim=3)


def test_parameter_count_of_a_known_network():
    # siren 3 -> 4 -> 4 -> 1: (3*4 + 4) + (4*4 + 4) + (4 + 1)
    m = build_model(SirenConfig(hidden_dim=4, hidden_layers=2, skip_in=()))
    assert parameter_count(m) == 16 + 20 + 5
