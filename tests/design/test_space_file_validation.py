"""Crafted design-space files are refused like crafted checkpoints.

``genie-inr explore --space FILE`` used to accept infinite eigenvalues, a wrong or zero basis, a head
the model does not have, NaN fractions, negative counts, k larger than the basis and integer tensors
(exit 0), and died with a ValueError on k = 0 (exit 1). Each is now exit 2 with one line naming the
file and the field, and no output folder. The hypothesis test mutates a valid file (values near the
float limits, wrong shapes and dtypes, odd metadata text) and loads it in-process: either it loads,
and then it is a valid space, or it raises GenieInputError.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import tempfile
from pathlib import Path

import hypothesis.strategies as st
import numpy as np
import pytest
import torch
from hypothesis import HealthCheck, given, settings
from safetensors import safe_open
from safetensors.torch import load_file, save_file

from genie_inr.checkpoint import bundled_bunny_checkpoint, load_checkpoint
from genie_inr.design import DesignSpace, SpaceBasis, load_design_space, save_design_space
from genie_inr.design.space_file import METADATA, TENSORS
from genie_inr.errors import GenieInputError
from genie_inr.model import Siren, SirenConfig

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fuzz"))
from bounded_cli import assert_refused  # noqa: E402

K = 4


def _parts(path: Path) -> tuple[dict[str, torch.Tensor], dict[str, str]]:
    with safe_open(str(path), framework="pt") as handle:
        metadata = dict(handle.metadata())
    return load_file(str(path)), metadata


def _craft(valid: Path, out: Path, tensors=None, drop=(), **metadata) -> Path:
    """Write ``valid`` with some tensors replaced ({name: function of the tensor}) and metadata fields set."""
    arrays, meta = _parts(valid)
    for name, change in (tensors or {}).items():
        arrays[name] = change(arrays[name]).contiguous()
    meta.update(metadata)
    for name in drop:
        arrays.pop(name, None)
        meta.pop(name, None)
    save_file(arrays, str(out), metadata=meta)
    return out


@pytest.fixture(scope="module")
def bunny_space(tmp_path_factory) -> Path:
    """The bundled bunny's design space, k = 4 of D = 129, from a 2,000-point volumetric Gram."""
    ckpt = load_checkpoint(bundled_bunny_checkpoint())
    path = tmp_path_factory.mktemp("space") / "valid.safetensors"
    return save_design_space(path, DesignSpace(ckpt, k=K, n=2000, seed=0))


def _with_entry(value: float, index: int = 0):
    def change(t: torch.Tensor) -> torch.Tensor:
        t = t.clone()
        t.view(-1)[index] = value
        return t

    return change


#: (case, crafted file, words the one stderr line must hold besides the file's name)
CASES = [
    ("infinite eigenvalue", {"tensors": {"eigenvalues": _with_entry(math.inf)}}, "eigenvalues", "infinite"),
    ("NaN in the basis", {"tensors": {"basis": _with_entry(math.nan, 5)}}, "basis", "NaN"),
    ("basis of the wrong shape", {"tensors": {"basis": lambda t: t[:, :2]}}, "tensor basis", "shape"),
    ("transposed vectors", {"tensors": {"vectors": lambda t: t.T}}, "tensor vectors", "shape"),
    ("zero basis", {"tensors": {"basis": torch.zeros_like}}, "basis", "sqrt(N / eigenvalue)"),
    ("huge basis", {"tensors": {"basis": lambda t: t * 1e300}}, "basis", "sqrt(N / eigenvalue)"),
    ("zero vectors and basis", {"tensors": {"vectors": torch.zeros_like, "basis": torch.zeros_like}}, "orthonormal"),
    ("negative head", {"head": "-1"}, "stored head -1", "out of range"),
    ("huge head", {"head": "99999999999999999999"}, "stored head 99999999999999999999", "out of range"),
    ("head that is no integer", {"head": "0.5"}, "head", "integer"),
    ("NaN explained fraction", {"head_explained_fraction": "nan"}, "head_explained_fraction", "finite"),
    ("explained fraction above 1", {"head_explained_fraction": "1.5"}, "head_explained_fraction", "[0, 1]"),
    ("negative point count", {"num_points": "-5"}, "num_points", "1.."),
    ("zero point count", {"num_points": "0"}, "num_points", "1.."),
    ("k larger than the basis", {"k": "10"}, "k = 10", "shape"),
    ("k larger than the model's D", {"k": "500"}, "k must be in 1..129", "got 500"),
    ("k = 0", {"k": "0"}, "k must be in 1..129", "got 0"),
    ("integer tensors", {"tensors": {n: lambda t: t.to(torch.int64) for n in TENSORS}}, "dtype I64", "float64"),
    ("float32 tensors", {"tensors": {n: lambda t: t.float() for n in TENSORS}}, "dtype F32", "float64"),
    ("negative eigenvalue", {"tensors": {"eigenvalues": _with_entry(-1.0, 128)}}, "eigenvalues", "non-negative"),
    ("scaling that is not the basis's", {"tensors": {"scaling": lambda t: t * 2}}, "scaling", "norms"),
    ("weights that do not sum to 1", {"sampling": "0.5*band:0.05+0.6*volumetric"}, "sum to 1", "1.1"),
    ("unknown sampling", {"sampling": "cloud"}, "unknown sampling distribution", "cloud"),
    ("bias that is not 0 or 1", {"bias": "yes"}, "bias", "0 or 1"),
    ("another trunk", {"trunk": "0" * 64}, "another network trunk", "fingerprint"),
    ("missing tensor", {"drop": ("vectors",)}, "tensor vectors", "missing"),
    ("missing field", {"drop": ("seed",)}, "metadata field seed", "missing"),
    ("unknown field", {"extra": "1"}, "unknown metadata field", "extra"),
]


#: The cases that also run through the CLI; the others are loaded in-process only (the same check).
CLI_CASES = {
    "infinite eigenvalue",
    "basis of the wrong shape",
    "zero basis",
    "negative head",
    "huge head",
    "NaN explained fraction",
    "negative point count",
    "k larger than the basis",
    "integer tensors",
    "k = 0",
}


def _crafted(bunny_space: Path, folder: Path, craft: dict) -> Path:
    craft = dict(craft)
    tensors, drop = craft.pop("tensors", None), craft.pop("drop", ())
    return _craft(bunny_space, folder / "space.safetensors", tensors, drop, **craft)


@pytest.mark.parametrize(
    ("case", "craft", "words"),
    [(c[0], c[1], c[2:]) for c in CASES if c[0] in CLI_CASES],
    ids=[c[0] for c in CASES if c[0] in CLI_CASES],
)
def test_explore_refuses_a_crafted_space_file(bunny_space, tmp_path, case, craft, words):
    _crafted(bunny_space, tmp_path, craft)
    result = assert_refused(["explore", "bunny", "--space", "space.safetensors", "--out", "out"], tmp_path)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("genie-inr: error: design space space.safetensors: "), lines[0]
    for word in words:
        assert word in lines[0], lines[0]
    assert not (tmp_path / "out").exists()


@pytest.fixture(scope="module")
def bunny():
    return load_checkpoint(bundled_bunny_checkpoint())


@pytest.mark.parametrize(("case", "craft", "words"), [(c[0], c[1], c[2:]) for c in CASES], ids=[c[0] for c in CASES])
def test_the_loader_refuses_a_crafted_space_file(bunny, bunny_space, tmp_path, case, craft, words):
    path = _crafted(bunny_space, tmp_path, craft)
    with pytest.raises(GenieInputError) as refusal:
        load_design_space(path, bunny)
    message = str(refusal.value)
    assert message.startswith(f"design space {path}: ") and "\n" not in message, message
    for word in words:
        assert word in message, message


def test_the_valid_file_still_loads(bunny, bunny_space):
    space = load_design_space(bunny_space, bunny)
    assert (space.head, space.k, space.spec.num_points, space.spec.sampling) == (0, K, 2000, "volumetric")
    assert space.spec.basis.shape == (129, K) and space.spec.basis.dtype == np.float64


def test_a_space_basis_built_in_python_is_checked_too(bunny, bunny_space):
    """The checks live in SpaceBasis and DesignSpace: a space made from Python gets them, not only the loader."""
    ckpt = bunny
    spec = load_design_space(bunny_space, ckpt).spec
    fields = {f.name: getattr(spec, f.name) for f in dataclasses.fields(spec) if f.init}
    bad = {
        "eigenvalues": spec.eigenvalues * np.inf,
        "basis": np.zeros_like(spec.basis),
        "vectors": spec.vectors.astype(np.float32),
        "num_points": -1,
        "head_explained_fraction": math.nan,
        "sampling": "1e308*surface",
        "seed": -3,
    }
    for name, value in bad.items():
        with pytest.raises(GenieInputError, match=name if name != "sampling" else "sum to 1"):
            SpaceBasis(**{**fields, name: value})
    with pytest.raises(GenieInputError, match="head 5 out of range"):
        DesignSpace(ckpt, head=5, basis=spec)
    with pytest.raises(GenieInputError, match="k = 0"):
        DesignSpace(ckpt, k=0, n=100)


# --- crafted files generated by hypothesis, loaded in-process --------------------------------------------


@pytest.fixture(scope="module")
def small_space(tmp_path_factory) -> tuple[Siren, DesignSpace, Path]:
    """A two-head 3 x 16 SIREN (D = 17 with the bias) and its head-1 space, k = 4, saved."""
    torch.manual_seed(0)
    model = Siren(SirenConfig(hidden_dim=16, hidden_layers=3, skip_in=(2,), out_dim=2, w0=6.0, w0_hidden=6.0))
    space = DesignSpace(model, head=1, k=K, n=500, seed=1)
    path = save_design_space(tmp_path_factory.mktemp("small-space") / "valid.safetensors", space)
    return model, space, path


NEAR_LIMITS = [
    math.inf,
    -math.inf,
    math.nan,
    1.7976931348623157e308,
    -1.7976931348623157e308,
    5e-324,
    2.2250738585072014e-308,
    0.0,
    -0.0,
    1e154,
    1e-154,
    1.0,
]


def _entry_near_a_limit(value: float, where: int):
    return lambda t: _with_entry(value, where % t.numel())(t)


def _tensor_change():
    """A function of a float64 tensor: one entry near a float limit, all scaled, reshaped or retyped."""
    return st.one_of(
        st.builds(_entry_near_a_limit, st.sampled_from(NEAR_LIMITS), st.integers(0, 10_000)),
        st.sampled_from([0.0, -1.0, 1e-300, 1e300, 1.0 + 1e-12, 1.0 + 1e-6, 2.0]).map(lambda s: lambda t: t * s),
        st.sampled_from(
            [
                lambda t: t.T if t.ndim == 2 else t[None],
                lambda t: t[..., :-1],
                lambda t: torch.cat([t, t[:1]]),
                lambda t: t.reshape(-1),
                lambda t: t[..., :0],
                lambda t: t.to(torch.int64),
                lambda t: t.to(torch.int32),
                lambda t: t.float(),
                lambda t: t.half(),
                lambda t: t.to(torch.bool),
                lambda t: t.to(torch.uint8),
                lambda t: torch.flip(t, dims=[0]),
            ]
        ),
    )


metadata_text = st.one_of(
    st.sampled_from(
        [
            "",
            "nan",
            "inf",
            "-inf",
            "-1",
            "0",
            "1",
            "2",
            "3",
            "4",
            "16",
            "17",
            "18",
            "-0",
            "00",
            "1e3",
            "1.5",
            " 1",
            "9" * 50,
            "1e308",
            "0.5",
            "1.0000000001",
            "1.0",
            "volumetric",
            "surface",
            "band:0.05",
            "band:1e308",
            "0.5*surface+0.6*volumetric",
            "0.5*surface+0.5*volumetric",
            "x" * 100,
            "true",
            "\x00",
            "0" * 64,
        ]
    ),
    st.text(max_size=20),
    st.integers(-(2**70), 2**70).map(str),
    st.floats().map(repr),
)

mutations = st.one_of(
    st.tuples(st.just("tensor"), st.sampled_from(TENSORS), _tensor_change()),
    st.tuples(st.just("metadata"), st.sampled_from(METADATA), metadata_text),
    st.tuples(st.just("drop"), st.sampled_from(TENSORS + METADATA), st.none()),
    st.tuples(st.just("extra tensor"), st.text(min_size=1, max_size=12).filter(lambda n: n not in TENSORS), st.none()),
    st.tuples(
        st.just("extra field"), st.text(min_size=1, max_size=12).filter(lambda n: n not in METADATA), metadata_text
    ),
)


def _assert_valid_space(space: DesignSpace, model: Siren) -> None:
    """What every loaded space must be, whatever the file held: the invariants of a space that was computed."""
    s = space.spec
    D = 17 if s.bias else 16
    assert 0 <= space.head < 2
    assert s.eigenvalues.dtype == s.vectors.dtype == s.basis.dtype == np.float64
    assert s.eigenvalues.shape == (D,) and s.vectors.shape == s.basis.shape == (D, s.k) and 1 <= s.k <= D
    for array in (s.eigenvalues, s.vectors, s.basis, s.scaling):
        assert np.all(np.isfinite(array))
    assert np.all(s.eigenvalues >= 0) and np.all(np.diff(s.eigenvalues) <= 0) and s.eigenvalues[s.k - 1] > 0
    assert s.num_points >= 1 and s.seed >= 0 and 0.0 <= s.head_explained_fraction <= 1.0 + 1e-9
    np.testing.assert_allclose(s.vectors.T @ s.vectors, np.eye(s.k), atol=1e-6)
    np.testing.assert_allclose(s.basis, s.vectors * np.sqrt(s.num_points / s.eigenvalues[: s.k]), rtol=1e-8)
    assert np.all(s.scaling > 0)
    X = torch.from_numpy(np.random.default_rng(0).uniform(-1, 1, size=(20, 3))).float()
    assert bool(torch.isfinite(space(X, torch.full((s.k,), 0.01, dtype=torch.float64))).all())


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(mutation=mutations)
def test_a_mutated_space_file_loads_as_a_valid_space_or_is_refused(small_space, mutation):
    model, original, valid = small_space
    kind, name, value = mutation
    with tempfile.TemporaryDirectory(prefix="genie-space-") as folder:
        path = Path(folder) / "space.safetensors"
        arrays, meta = _parts(valid)
        if kind == "tensor":
            arrays[name] = value(arrays[name]).contiguous()
        elif kind == "metadata":
            meta[name] = value
        elif kind == "drop":
            arrays.pop(name, None)
            meta.pop(name, None)
        elif kind == "extra tensor":
            arrays[name] = torch.zeros(2, dtype=torch.float64)
        else:
            meta[name] = value
        try:
            save_file(arrays, str(path), metadata=meta)
        except Exception:  # noqa: BLE001 - safetensors refuses to write some of these (a name clash): nothing to load
            return
        try:
            space = load_design_space(path, model)
        except GenieInputError:
            return
    _assert_valid_space(space, model)
    changed = {name} if kind in ("tensor", "metadata") else set()
    fields = {"eigenvalues", "vectors", "basis", "num_points", "sampling", "seed", "bias", "trunk"}
    for field in (fields | {"head_explained_fraction"}) - changed:
        a, b = getattr(space.spec, field), getattr(original.spec, field)
        assert np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b, field
    if kind == "metadata" and name in ("num_points", "seed", "k", "head", "sampling"):
        loaded = {"num_points": space.spec.num_points, "seed": space.spec.seed, "k": space.k, "head": space.head}
        assert str(loaded.get(name, space.spec.sampling)) == value  # read back exactly as written
