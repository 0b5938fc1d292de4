"""Strict JSON: NaN and infinities are written as null with a companion field, and read back by our readers."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import torch

from genie_inr.checkpoint import Checkpoint, load_checkpoint, save_checkpoint
from genie_inr.checkpoint.safetensors_header import read_safetensors_header
from genie_inr.io import json_text, restore_nonfinite, strict_json_data, write_json
from genie_inr.model import Siren, SirenConfig


def _refuse_constant(name: str) -> float:
    raise ValueError(f"not JSON: {name}")


def strict_loads(text: str):
    """Parse ``text`` as RFC 8259 JSON: NaN, Infinity and -Infinity are refused."""
    return json.loads(text, parse_constant=_refuse_constant)


def test_the_strict_parser_refuses_what_python_writes_by_default():
    with pytest.raises(ValueError, match="not JSON: Infinity"):
        strict_loads(json.dumps({"x": math.inf}))


def test_a_nonfinite_value_becomes_null_with_a_companion_naming_it():
    data = {"condition_number": math.inf, "low": -math.inf, "eta": math.nan, "ok": 0.5}
    assert strict_loads(json_text(data)) == {
        "condition_number": None,
        "condition_number_nonfinite": "inf",
        "low": None,
        "low_nonfinite": "-inf",
        "eta": None,
        "eta_nonfinite": "nan",
        "ok": 0.5,
    }


def test_nonfinite_entries_of_lists_are_named_by_their_index_path():
    data = {"eigenvalues": [1.0, math.nan, [2.0, -math.inf]], "rows": [{"cd": math.inf}, {"cd": 1.0}]}
    assert strict_loads(json_text(data)) == {
        "eigenvalues": [1.0, None, [2.0, None]],
        "eigenvalues_nonfinite": {"1": "nan", "2/1": "-inf"},
        "rows": [{"cd": None, "cd_nonfinite": "inf"}, {"cd": 1.0}],  # an object in a list keeps its own companions
    }


def test_numpy_values_tuples_and_values_no_key_holds():
    data = {"a": np.float32("inf"), "b": np.array([0.0, np.nan, 2.0]), "n": np.int64(7), "t": (1, 2)}
    assert strict_json_data(data) == {
        "a": None,
        "a_nonfinite": "inf",
        "b": [0.0, None, 2.0],
        "b_nonfinite": {"1": "nan"},
        "n": 7,
        "t": [1, 2],
    }
    assert strict_loads(json_text([math.nan, 1.0])) == [None, 1.0]  # nothing can hold a companion
    assert strict_loads(json_text(math.inf)) is None


def test_a_taken_companion_name_is_a_programming_error():
    with pytest.raises(ValueError, match="companion field 'x_nonfinite' is taken"):
        json_text({"x": math.inf, "x_nonfinite": 1})


def _same(a, b) -> bool:
    """Equality with NaN equal to NaN."""
    if isinstance(a, float) and isinstance(b, float):
        return (math.isnan(a) and math.isnan(b)) or a == b
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return type(a) is type(b) and a == b


@pytest.mark.parametrize(
    "data",
    [
        {"cond": math.inf, "eta": 0.25},
        {"lam": [1.0, math.nan, [math.inf, 3.0]], "nested": {"x": -math.inf, "rows": [{"y": math.nan}]}},
        {"none": None, "text": "inf", "list": []},  # an ordinary null stays null
    ],
)
def test_reading_back_restores_every_nonfinite_number(data):
    assert _same(restore_nonfinite(strict_loads(json_text(data))), data)


def test_a_companion_that_does_not_fit_is_kept_as_an_ordinary_field():
    odd = {"x": 1.0, "x_nonfinite": "inf", "y": [None], "y_nonfinite": {"3": "nan"}, "z": None, "z_nonfinite": "big"}
    assert restore_nonfinite(odd) == odd
    assert restore_nonfinite({"legacy": math.inf}) == {"legacy": math.inf}  # NaN/Infinity of older files


def test_write_json_writes_strict_json(tmp_path):
    path = write_json(tmp_path / "r.json", {"cond": math.inf})
    assert strict_loads(path.read_text()) == {"cond": None, "cond_nonfinite": "inf"}


def test_checkpoint_metadata_is_strict_json_and_loads_back(tmp_path):
    torch.manual_seed(0)
    model = Siren(SirenConfig(hidden_dim=8, hidden_layers=2, skip_in=()))
    edit = {"diagnostics": {"condition_number": math.inf, "eta": 0.5}, "losses": [1.0, math.nan]}
    ckpt = Checkpoint(model, training={"final_loss": math.nan}, edits=[edit])
    path = save_checkpoint(tmp_path / "m.safetensors", ckpt)
    metadata = read_safetensors_header(path).metadata
    for key in ("architecture", "normalization", "head_names", "training", "edits"):
        strict_loads(metadata[key])
    assert strict_loads(metadata["edits"])[0]["diagnostics"] == {
        "condition_number": None,
        "condition_number_nonfinite": "inf",
        "eta": 0.5,
    }
    back = load_checkpoint(path)
    assert back.edits[0]["diagnostics"] == {"condition_number": math.inf, "eta": 0.5}
    assert math.isnan(back.edits[0]["losses"][1]) and math.isnan(back.training["final_loss"])
