"""Interop with the authors' released two-head bunny model (../shared/models)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import torch

from genie_inr.errors import GenieInputError
from genie_inr.gram import sampled_gram
from genie_inr.interop import load_authors_model
from genie_inr.model import head_parameters
from genie_inr.modes import deformation_modes, explained_fraction
from genie_inr.sampling import VolumetricSampling
from genie_inr.shapes import make_shape


@pytest.fixture(scope="module")
def released_path(authors_model: Path | None) -> Path:
    if authors_model is None:
        pytest.skip("the authors' model is in ../shared/models only")
    return authors_model


def reference_forward(data: dict, X: np.ndarray) -> np.ndarray:
    """The authors' forward pass from their README, in float64 NumPy."""
    h = X
    for i, layer in enumerate(data["layers"]):
        if i in data["meta"]["skip_in"]:
            h = np.concatenate([h, X], axis=1) / math.sqrt(2)
        h = np.sin(layer["w0"] * (h @ np.asarray(layer["weight"]).T + np.asarray(layer["bias"])))
    return h @ np.asarray(data["final"]["weight"]).T + np.asarray(data["final"]["bias"])


@pytest.fixture(scope="module")
def released(released_path: Path) -> dict:
    return json.loads(released_path.read_text())


def test_imported_json_model_gives_the_authors_outputs(released, released_path):
    model = load_authors_model(released_path)
    assert model.num_heads == 2 and model.config.skip_in == (4,)
    X = np.random.default_rng(0).uniform(-1, 1, size=(2000, 3))
    ours = model(torch.from_numpy(X.astype(np.float32))).detach().double().numpy()
    np.testing.assert_allclose(ours, reference_forward(released, X.astype(np.float32).astype(np.float64)), atol=2e-5)


def test_state_dict_import_matches_the_json_import(released_path, tmp_path):
    model = load_authors_model(released_path)
    path = tmp_path / "multihead.pth"
    torch.save(model.state_dict(), path)
    again = load_authors_model(path)
    assert again.config == model.config
    x = torch.rand(100, 3)
    assert torch.equal(again(x), model(x))


def test_reference_explained_fractions_are_reproduced(released_path, shared_models):
    model = load_authors_model(released_path)
    reference = json.loads((shared_models / "bunny_ear.meta.json").read_text())
    gram = sampled_gram(model, make_shape("sphere"), VolumetricSampling(), 120_000, seed=0, bias=False, progress=False)
    modes = deformation_modes(gram)
    for head, key in ((0, "expl_source_topk"), (1, "expl_target_topk")):
        ours = explained_fraction(modes, head_parameters(model, head, bias=False), 20)
        assert ours == pytest.approx(reference[key], abs=5e-3)
    assert modes.eigenvalues[0] == pytest.approx(reference["top_eigenvalues"][0], rel=0.02)


def test_files_that_are_not_authors_models_are_refused(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"meta": {}}')
    with pytest.raises(GenieInputError, match="not a GENIE model"):
        load_authors_model(bad)
    junk = tmp_path / "junk.pth"
    junk.write_bytes(b"junk")
    with pytest.raises(GenieInputError, match="weights_only"):
        load_authors_model(junk)
    with pytest.raises(GenieInputError, match="not found"):
        load_authors_model(tmp_path / "missing.json")
