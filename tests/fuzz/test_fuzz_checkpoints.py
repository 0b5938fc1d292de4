"""Crafted checkpoints (header, metadata, tensors): every one is refused with exit 2, cleanly and cheaply."""

from __future__ import annotations

import json
import math

import hypothesis.strategies as st
import torch
from bounded_cli import assert_refused
from conftest import scratch_folder
from hypothesis import HealthCheck, given, settings
from safetensors import safe_open
from safetensors.torch import load_file, save_file

FUZZ = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

COMMANDS = {
    "mesh": lambda ckpt: ["mesh", ckpt, "-o", "out.ply", "--resolution", "8", "--json", "out.json"],
    "modes": lambda ckpt: ["modes", ckpt, "--n", "200", "--num-modes", "2", "--json", "out.json"],
    "edit": lambda ckpt: ["edit", ckpt, "--amplitudes", "0=0.01", "--n", "200", "-o", "out.safetensors"],
}

json_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=20),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=12,
)
not_a_positive_finite = st.one_of(
    st.floats(max_value=0.0),
    st.just(math.nan),
    st.just(math.inf),
    st.text(max_size=5),
    st.none(),
    st.lists(st.integers()),
)


def _parts(path):
    with safe_open(str(path), framework="pt") as handle:
        metadata = dict(handle.metadata())
    return load_file(str(path)), metadata


def _architecture_mutation():
    """A change of one architecture field that no file of these tensors can satisfy."""
    return st.one_of(
        st.tuples(st.just("hidden_dim"), st.integers().filter(lambda v: v != 16) | st.floats() | st.text(max_size=4)),
        st.tuples(st.just("hidden_layers"), st.integers().filter(lambda v: v != 3) | st.floats()),
        st.tuples(st.just("in_dim"), st.integers().filter(lambda v: v != 3) | st.floats(3.0001, 3.9)),
        st.tuples(st.just("out_dim"), st.integers().filter(lambda v: v != 2) | st.booleans()),
        st.tuples(st.just("w0"), not_a_positive_finite),
        st.tuples(st.just("skip_in"), st.lists(st.integers(), min_size=1).filter(lambda v: v != [2]) | st.text()),
        st.tuples(st.text(min_size=1, max_size=10).filter(lambda k: k not in ("name",)), json_values).filter(
            lambda kv: kv[0] not in ("in_dim", "hidden_dim", "hidden_layers", "out_dim", "w0", "w0_hidden", "skip_in")
        ),
        st.tuples(st.just("name"), st.text(max_size=10).filter(lambda n: n != "siren") | st.integers()),
    )


@FUZZ
@given(mutation=_architecture_mutation(), command=st.sampled_from(sorted(COMMANDS)))
def test_architecture_metadata_that_does_not_match_the_tensors(valid_checkpoint, mutation, command):
    tensors, metadata = _parts(valid_checkpoint)
    architecture = json.loads(metadata["architecture"])
    architecture[mutation[0]] = mutation[1]
    metadata["architecture"] = json.dumps(architecture)
    with scratch_folder() as folder:
        save_file(tensors, str(folder / "bad.safetensors"), metadata=metadata)
        assert_refused(COMMANDS[command]("bad.safetensors"), folder)


@FUZZ
@given(
    key=st.sampled_from(["normalization", "head_names", "training", "edits", "format_version", "architecture"]),
    value=json_values,
)
def test_metadata_fields_of_the_wrong_kind(valid_checkpoint, key, value):
    tensors, metadata = _parts(valid_checkpoint)
    valid = {
        "normalization": lambda v: (
            isinstance(v, dict)
            and isinstance(v.get("center"), list)
            and len(v["center"]) == 3
            and all(isinstance(c, int | float) and math.isfinite(c) for c in v["center"])
            and isinstance(v.get("scale"), int | float)
            and math.isfinite(v["scale"])
            and v["scale"] > 0
        ),
        "head_names": lambda v: isinstance(v, list) and len(v) == 2 and all(isinstance(n, str) for n in v),
        "training": lambda v: isinstance(v, dict),
        "edits": lambda v: isinstance(v, list),
        "format_version": lambda v: v == "1",
        "architecture": lambda v: False,
    }[key]
    if valid(value):
        return
    metadata[key] = value if key == "format_version" and isinstance(value, str) else json.dumps(value)
    with scratch_folder() as folder:
        save_file(tensors, str(folder / "bad.safetensors"), metadata=metadata)
        assert_refused(COMMANDS["mesh"]("bad.safetensors"), folder)


@FUZZ
@given(
    name=st.sampled_from(["layers.0.linear.weight", "layers.2.linear.bias", "final.weight", "final.bias"]),
    value=st.sampled_from([math.nan, math.inf, -math.inf]),
    index=st.integers(0, 10_000),
)
def test_non_finite_weights_are_refused_naming_the_tensor(valid_checkpoint, name, value, index):
    tensors, metadata = _parts(valid_checkpoint)
    flat = tensors[name].reshape(-1)
    flat[index % flat.numel()] = value
    with scratch_folder() as folder:
        save_file(tensors, str(folder / "bad.safetensors"), metadata=metadata)
        assert_refused(COMMANDS["modes"]("bad.safetensors"), folder, message=f"'{name}'")


@FUZZ
@given(
    change=st.one_of(
        st.tuples(st.just("drop"), st.sampled_from(["layers.1.linear.weight", "final.bias"])),
        st.tuples(st.just("extra"), st.text(min_size=1, max_size=20)),
        st.tuples(st.just("reshape"), st.sampled_from(["layers.1.linear.weight", "final.weight"])),
        st.tuples(st.just("dtype"), st.sampled_from([torch.int32, torch.int64, torch.uint8, torch.bool])),
    )
)
def test_missing_extra_reshaped_or_integer_tensors(valid_checkpoint, change):
    tensors, metadata = _parts(valid_checkpoint)
    kind, arg = change
    if kind == "drop":
        del tensors[arg]
    elif kind == "extra":
        if arg in tensors:
            return
        tensors[arg] = torch.zeros(2)
    elif kind == "reshape":
        tensors[arg] = tensors[arg].reshape(-1)[:-1].clone()
    else:
        tensors["final.bias"] = tensors["final.bias"].to(arg)
    with scratch_folder() as folder:
        save_file(tensors, str(folder / "bad.safetensors"), metadata=metadata)
        assert_refused(COMMANDS["edit"]("bad.safetensors"), folder)


@FUZZ
@given(
    damage=st.one_of(
        st.tuples(st.just("truncate"), st.floats(0.0, 0.999)),
        st.tuples(st.just("length"), st.integers(0, 2**64 - 1)),
        st.tuples(st.just("header"), st.binary(max_size=200)),
        st.tuples(st.just("offsets"), st.integers(-(2**40), 2**40)),
    )
)
def test_damaged_safetensors_containers(valid_checkpoint, damage):
    data = bytearray(valid_checkpoint.read_bytes())
    n = int.from_bytes(data[:8], "little")
    kind, arg = damage
    if kind == "truncate":
        data = data[: int(len(data) * arg)]
    elif kind == "length":
        if arg == n:
            return
        data[:8] = arg.to_bytes(8, "little")
    elif kind == "header":
        data = data[:8] + arg + data[8 + n :]
        data[:8] = len(arg).to_bytes(8, "little")
    else:
        header = json.loads(data[8 : 8 + n])
        begin, end = header["final.bias"]["data_offsets"]
        if arg in (0,):
            return
        header["final.bias"]["data_offsets"] = [begin, end + arg]
        text = json.dumps(header).encode()
        data = len(text).to_bytes(8, "little") + text + data[8 + n :]
    with scratch_folder() as folder:
        (folder / "bad.safetensors").write_bytes(bytes(data))
        assert_refused(COMMANDS["mesh"]("bad.safetensors"), folder)
