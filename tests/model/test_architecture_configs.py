"""The architectures' configs, importable without torch, are the ones the models are built from."""

import subprocess
import sys

from genie_inr.model import ARCHITECTURE_CONFIGS, ARCHITECTURES, architecture_config, build_model


def test_every_architecture_has_its_config_under_the_same_name():
    assert list(ARCHITECTURE_CONFIGS) == list(ARCHITECTURES)
    assert all(ARCHITECTURES[name][0] is cls for name, cls in ARCHITECTURE_CONFIGS.items())
    for name in ARCHITECTURE_CONFIGS:
        model = build_model(architecture_config(name, hidden_dim=8, hidden_layers=6, out_dim=2))
        assert (model.final.in_features, model.num_heads) == (8, 2)


def test_the_configs_import_without_torch():
    probe = "import sys, genie_inr.model.architecture_configs, genie_inr.training.config; print('torch' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True, timeout=600)
    assert done.stdout.strip() == "False"
