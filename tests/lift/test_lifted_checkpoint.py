"""A lifted checkpoint round-trips bit for bit, meshes like the plain model, and crafted files are refused."""

import json

import numpy as np
import pytest
import torch
from safetensors.torch import load_file, save_file

import genie_inr as gi
from genie_inr.checkpoint import (
    Checkpoint,
    bundled_bunny_checkpoint,
    load_checkpoint,
    read_safetensors_header,
    save_checkpoint,
)
from genie_inr.edit import edited_copy
from genie_inr.errors import GenieInputError
from genie_inr.lift import LiftedModel, expected_lifted_state_shapes, lift, partition_from_record
from genie_inr.mesh import extract_mesh, grid_features
from genie_inr.model import head_parameters
from genie_inr.shapes import Normalization


@pytest.fixture()
def lifted_file(tmp_path, closed_form_model):
    lifted = lift(closed_form_model, 4, 2)
    delta = np.random.default_rng(0).normal(scale=1e-3, size=lifted.final.in_features)
    edited = edited_copy(lifted, 1, delta, bias=False)  # every w_k different: a round trip that can fail
    ckpt = Checkpoint(edited, Normalization(center=(0.1, 0.0, -0.2), scale=2.5), ["torus", "sphere"], {"steps": 3})
    return edited, save_checkpoint(tmp_path / "lifted.safetensors", ckpt)


def _rewrite(path, out, tensors=None, metadata=None):
    """Write ``path``'s tensors and metadata to ``out``, with the given changes."""
    header = read_safetensors_header(path)
    t = load_file(str(path))
    t.update(tensors or {})
    save_file(t, str(out), metadata={**header.metadata, **(metadata or {})})
    return out


def test_a_lifted_checkpoint_round_trips_bit_for_bit(lifted_file):
    model, path = lifted_file
    back = load_checkpoint(path)
    assert isinstance(back.model, LiftedModel)
    assert back.model.partition == model.partition and back.head_names == ["torus", "sphere"]
    a, b = model.state_dict(), back.model.state_dict()
    assert a.keys() == b.keys() and {"final.weight", "final.bias", "partition_knots"} <= set(a)
    assert all(k.startswith("base.") for k in set(a) - {"final.weight", "final.bias", "partition_knots"})
    for k in a:
        assert torch.equal(a[k], b[k]), k
    x = torch.rand(200, 3) * 2 - 1
    with torch.no_grad():
        assert torch.equal(model(x), back.model(x))
    assert json.loads(read_safetensors_header(path).metadata["lift"]) == {"functions_per_axis": 4, "degree": 2}
    assert back.model.final.weight.shape == (2, 64 * 65)


def test_the_mesh_of_a_lifted_checkpoint_is_the_plain_models_mesh(tmp_path):
    plain = gi.load_checkpoint(bundled_bunny_checkpoint()).model
    path = save_checkpoint(tmp_path / "bunny-lifted.safetensors", Checkpoint(lift(plain, 4)))
    lifted = load_checkpoint(path).model
    V0, F0 = extract_mesh(plain, 40)
    V1, F1 = extract_mesh(lifted, 40)
    assert np.array_equal(F0, F1) and np.abs(V1 - V0).max() <= 1e-5
    V2, F2 = grid_features(lifted, 40).mesh(head_parameters(lifted, 0))
    assert np.array_equal(F0, F2) and np.abs(V2 - V0).max() <= 1e-5


def test_a_crafted_final_layer_shape_is_refused(lifted_file, tmp_path):
    _, path = lifted_file
    bad = _rewrite(path, tmp_path / "bad.safetensors", {"final.weight": torch.zeros(2, 27 * 65)})
    with pytest.raises(GenieInputError, match="final.weight"):
        load_checkpoint(bad)


@pytest.mark.parametrize(
    ("record", "message"),
    [
        ({"functions_per_axis": 3, "degree": 2}, "partition_knots|final.weight"),  # valid, not the file's
        ({"functions_per_axis": 4, "degree": 5}, "degree"),
        ({"functions_per_axis": 2, "degree": 2}, "at least 3"),
        ({"functions_per_axis": 4.0, "degree": 2}, "integer"),
        ({"functions_per_axis": True, "degree": 2}, "integer"),
        ({"functions_per_axis": 4}, "keys"),
        ({"functions_per_axis": 4, "degree": 2, "knots": [0]}, "keys"),
        ({"functions_per_axis": 10**9, "degree": 2}, "more than the tensors"),
        ([4, 2], "JSON dict"),
    ],
)
def test_bad_partition_metadata_is_refused(lifted_file, tmp_path, record, message):
    _, path = lifted_file
    bad = _rewrite(path, tmp_path / "bad.safetensors", metadata={"lift": json.dumps(record)})
    with pytest.raises(GenieInputError, match=message):
        load_checkpoint(bad)


def test_knots_that_disagree_with_the_partition_are_refused(lifted_file, tmp_path):
    _, path = lifted_file
    knots = load_file(str(path))["partition_knots"].clone()
    knots[3] = 0.25
    with pytest.raises(GenieInputError, match="partition_knots"):
        load_checkpoint(_rewrite(path, tmp_path / "bad.safetensors", {"partition_knots": knots}))


def test_a_plain_file_claiming_a_lift_is_refused(tmp_path, closed_form_model):
    path = save_checkpoint(tmp_path / "plain.safetensors", Checkpoint(closed_form_model))
    bad = _rewrite(
        path, tmp_path / "bad.safetensors", metadata={"lift": json.dumps({"functions_per_axis": 3, "degree": 2})}
    )
    with pytest.raises(GenieInputError, match="missing|not part"):
        load_checkpoint(bad)


def test_expected_shapes_come_from_the_config_and_the_partition(closed_form_model):
    shapes = expected_lifted_state_shapes(
        closed_form_model.config, partition_from_record({"functions_per_axis": 5, "degree": 3}), 1000
    )
    assert shapes["final.weight"] == (2, 125 * 65) and shapes["partition_knots"] == (9,)
    assert shapes["base.final.weight"] == (2, 64)
