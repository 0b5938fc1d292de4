"""Crafted authors' models (JSON exports and .pth state dicts): refused cleanly, bounded by the data present."""

from __future__ import annotations

import json
import math

import hypothesis.strategies as st
import torch
from bounded_cli import assert_refused
from conftest import scratch_folder
from hypothesis import HealthCheck, given, settings

FUZZ = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
IMPORT = ["import", "model.json", "-o", "out.safetensors"]


def _valid_export(hidden: int = 4, layers: int = 2) -> dict:
    def matrix(rows, cols):
        return [[0.1 * (r + c) for c in range(cols)] for r in range(rows)]

    return {
        "meta": {
            "in_dim": 3,
            "hidden_dim": hidden,
            "hidden_layers": layers,
            "out_dim": 1,
            "skip_in": [],
            "w0": 30.0,
            "w0_hidden": 30.0,
        },
        "layers": [
            {"weight": matrix(hidden, 3 if i == 0 else hidden), "bias": [0.0] * hidden, "w0": 30.0}
            for i in range(layers)
        ],
        "final": {"weight": matrix(1, hidden), "bias": [0.0]},
    }


@FUZZ
@given(
    field=st.sampled_from(["in_dim", "hidden_dim", "hidden_layers", "out_dim"]),
    value=st.one_of(st.integers(5, 10**12), st.integers(-(10**6), 0), st.floats(), st.text(max_size=4), st.booleans()),
)
def test_meta_that_asks_for_more_than_the_layers_hold(field, value):
    data = _valid_export()
    if value == data["meta"][field] and type(value) is int:
        return
    data["meta"][field] = value
    with scratch_folder() as folder:
        (folder / "model.json").write_text(json.dumps(data))
        assert_refused(IMPORT, folder)


@FUZZ
@given(depth=st.integers(1_000, 300_000), where=st.sampled_from(["root", "weight", "meta"]))
def test_deep_nesting(depth, where):
    nested = "[" * depth + "]" * depth
    text = {
        "root": nested,
        "weight": json.dumps(_valid_export()).replace('"weight": [[0.0', f'"weight": [{nested}, [0.0', 1),
        "meta": json.dumps(_valid_export()).replace('"in_dim": 3', f'"in_dim": {nested}', 1),
    }[where]
    with scratch_folder() as folder:
        (folder / "model.json").write_text(text)
        assert_refused(IMPORT, folder)


@FUZZ
@given(
    layer=st.integers(0, 1),
    key=st.sampled_from(["weight", "bias"]),
    value=st.one_of(
        st.just(math.nan), st.just(math.inf), st.text(max_size=3), st.none(), st.lists(st.integers(), max_size=2)
    ),
)
def test_ragged_non_numeric_or_non_finite_weights(layer, key, value):
    data = _valid_export()
    target = data["layers"][layer][key]
    if key == "weight":
        target[0][0] = value
    else:
        target[0] = value
    with scratch_folder() as folder:
        (folder / "model.json").write_text(json.dumps(data).replace("NaN", "NaN"))
        assert_refused(IMPORT, folder)


state_values = st.one_of(
    st.none(),
    st.integers(),
    st.text(max_size=5),
    st.builds(lambda n: torch.zeros(n, dtype=torch.int64), st.integers(0, 4)),
    st.builds(lambda n: torch.full((n,), math.nan), st.integers(1, 4)),
    st.lists(st.integers(), max_size=3),
)


@st.composite
def broken_state(draw):
    """A state dict (or another structure) that is not the authors' SIREN, in one way."""
    hidden = 4
    good = {
        "layers.0.linear.weight": torch.zeros(hidden, 3),
        "layers.0.linear.bias": torch.zeros(hidden),
        "layers.1.linear.weight": torch.zeros(hidden, hidden),
        "layers.1.linear.bias": torch.zeros(hidden),
        "final.weight": torch.zeros(1, hidden),
        "final.bias": torch.zeros(1),
    }
    kind = draw(st.sampled_from(["not-a-dict", "bad-key", "bad-value", "missing", "shape", "gap", "nan"]))
    if kind == "not-a-dict":
        return draw(
            st.one_of(
                st.lists(st.integers(), max_size=3),
                st.integers(),
                st.text(max_size=5),
                st.builds(torch.zeros, st.integers(0, 3)),
            )
        )
    if kind == "bad-key":
        good[draw(st.one_of(st.integers(), st.text(max_size=12).filter(lambda k: k not in good)))] = torch.zeros(1)
    elif kind == "bad-value":
        good[draw(st.sampled_from(sorted(good)))] = draw(state_values)
    elif kind == "missing":
        del good[draw(st.sampled_from(sorted(k for k in good if k != "final.weight")))]
    elif kind == "shape":
        name = draw(st.sampled_from(sorted(good)))
        shape = tuple(draw(st.lists(st.integers(0, 6), min_size=0, max_size=3)))
        good[name] = torch.zeros(shape) if shape != tuple(good[name].shape) else torch.zeros(7, 7, 7)
    elif kind == "gap":
        good["layers.7.linear.weight"] = torch.zeros(hidden, hidden)
        good["layers.7.linear.bias"] = torch.zeros(hidden)
    else:
        good["layers.1.linear.weight"][0, 0] = draw(st.sampled_from([math.nan, math.inf]))
    if draw(st.booleans()):
        return {"state_dict": good}
    return good


@FUZZ
@given(state=broken_state())
def test_malformed_state_dicts(state):
    with scratch_folder() as folder:
        torch.save(state, folder / "model.pth")
        assert_refused(["import", "model.pth", "-o", "out.safetensors"], folder)
