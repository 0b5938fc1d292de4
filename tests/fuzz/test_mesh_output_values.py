"""Mesh outputs are finite and exact: a field or frame that would give NaN or infinite vertices is refused, and
mesh files keep float64 coordinates bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from bounded_cli import run_bounded
from checkpoint_rewrite import rewrite

from genie_inr.errors import GenieInputError
from genie_inr.mesh import marching_cubes_mesh
from genie_inr.shapes import load_mesh, save_mesh


def test_mesh_output_that_would_be_infinite_is_refused_and_not_written(work):
    rewrite(work / "A.safetensors", work / "tiny.safetensors", normalization={"center": [0, 0, 0], "scale": 1e-320})
    result = run_bounded(["mesh", "tiny.safetensors", "-o", "m.ply", "--resolution", "16"], work)
    assert result.code == 2 and not (work / "m.ply").exists(), result.stderr
    assert "NaN or infinite" in result.stderr or "no zero crossing" in result.stderr


def test_a_nan_field_is_not_called_negative_everywhere():
    values = -np.ones((8, 8, 8))
    values[3, 3, 3] = np.nan
    with pytest.raises(GenieInputError, match="NaN or infinite at 1 of 512 grid nodes"):
        marching_cubes_mesh(values)


@pytest.mark.parametrize("suffix", [".ply", ".obj"])
def test_mesh_files_keep_float64_coordinates_bit_for_bit(tmp_path, suffix):
    V = np.array([[0.0, 0.0, 0.0], [1e300, 0.0, 0.0], [0.0, 1e300 / 3, 0.1]])
    F = np.array([[0, 1, 2]])
    save_mesh(tmp_path / f"m{suffix}", V, F)
    V2, F2 = load_mesh(tmp_path / f"m{suffix}")
    assert np.array_equal(V, V2) and np.array_equal(F, F2)
    with pytest.raises(GenieInputError, match="NaN or infinite"):
        save_mesh(tmp_path / f"n{suffix}", np.array([[np.inf, 0, 0], [1, 0, 0], [0, 1, 0]]), F)
    assert not (tmp_path / f"n{suffix}").exists()
