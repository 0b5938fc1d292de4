"""Hand-made hostile model files: checkpoints, JSON exports and state dicts, each refused with exit 2.

A checkpoint whose metadata asks for more than its tensors hold, an 11 MB tensor name, NaN weights and bad
metadata values; a JSON export nested 200,000 deep or asking for 40 GB; state dicts of the wrong structure.
The hypothesis-driven variants of these are in ``test_fuzz_checkpoints.py`` and ``test_fuzz_imports.py``.
"""

from __future__ import annotations

import json

import pytest
import torch
from bounded_cli import assert_refused
from checkpoint_rewrite import architecture, rewrite
from safetensors.torch import load_file


@pytest.mark.parametrize("fields", [{"hidden_dim": 20000}, {"hidden_layers": 200000}, {"hidden_dim": 10**12}])
def test_an_architecture_bigger_than_the_tensors_is_refused_before_building_anything(work, fields):
    rewrite(work / "A.safetensors", work / "big.safetensors", architecture=architecture(**fields))
    result = assert_refused(["mesh", "big.safetensors", "-o", "m.ply"], work, "more than the tensors present")
    assert len(result.stderr) < 400  # bounded in memory and CPU time by run_bounded's limits, not by the clock


def test_an_11_megabyte_error_is_cut_to_one_line(work):
    huge_name = "x" * 2_000_000
    tensors = {**load_file(str(work / "A.safetensors")), huge_name: torch.zeros(1)}
    rewrite(work / "A.safetensors", work / "long.safetensors", tensors=tensors)
    result = assert_refused(["mesh", "long.safetensors", "-o", "m.ply"], work)
    assert len(result.stderr) <= 401


def test_nan_weights_are_refused_naming_file_and_tensor(work):
    tensors = load_file(str(work / "A.safetensors"))
    tensors["final.weight"][0, 0] = float("nan")
    rewrite(work / "A.safetensors", work / "nan.safetensors", tensors=tensors)
    result = assert_refused(["modes", "nan.safetensors", "--n", "300", "--num-modes", "2"], work, "'final.weight'")
    assert "nan.safetensors" in result.stderr


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"architecture": architecture(w0=float("nan"))}, "w0"),
        ({"architecture": architecture(in_dim=3.7)}, "in_dim' must be an integer"),
        ({"normalization": {"center": [0, 0, 0], "scale": 0}}, "scale must be a positive finite number"),
        ({"normalization": {"center": [0, 0, 0], "scale": -2.0}}, "scale must be a positive finite number"),
        ({"normalization": {"center": [float("nan"), 0, 0], "scale": 1.0}}, "centre must be 3 finite numbers"),
        ({"head_names": ["a", {"b": 1}]}, "head_names must be 2 strings"),
        ({"head_names": ["a"]}, "head_names must be 2 strings"),
    ],
)
def test_bad_metadata_values_are_refused_naming_the_field(work, change, message):
    rewrite(work / "A.safetensors", work / "bad.safetensors", **change)
    assert_refused(["mesh", "bad.safetensors", "-o", "m.ply", "--resolution", "16"], work, message)


@pytest.mark.parametrize("depth", [200_000])
def test_json_import_nested_200000_deep(work, depth):
    (work / "deep.json").write_text("[" * depth + "]" * depth)
    assert_refused(["import", "deep.json", "-o", "x.safetensors"], work, "nested too deep")


def test_json_import_that_asks_for_40_gigabytes(work):
    export = {
        "meta": {"in_dim": 3, "hidden_dim": 100_000, "hidden_layers": 2, "out_dim": 1, "w0": 30.0},
        "layers": [{"weight": [[0.0, 0.0, 0.0]], "bias": [0.0], "w0": 30.0}] * 2,
        "final": {"weight": [[0.0]], "bias": [0.0]},
    }
    (work / "big.json").write_text(json.dumps(export))
    assert_refused(["import", "big.json", "-o", "x.safetensors"], work, "hidden_dim = 100000")


def test_malformed_state_dict_structures(work):
    for i, state in enumerate(
        [[1, 2], {"final.weight": torch.zeros(1, 4)}, {"final.weight": torch.zeros(1, 4), "layers.x.linear.weight": 1}]
    ):
        torch.save(state, work / f"s{i}.pth")
        assert_refused(["import", f"s{i}.pth", "-o", "x.safetensors"], work)
