import copy

import numpy as np
import pytest
import torch
from torch import nn

from genie_inr.checkpoint import Checkpoint
from genie_inr.mesh import extract_mesh, reachable_blocks
from genie_inr.metrics import surface_distances
from genie_inr.model import with_head_parameters
from genie_inr.view import ShapeEditor

R = 48


@pytest.fixture(scope="module")
def editor(closed_form_model):
    ckpt = Checkpoint(closed_form_model, head_names=["torus", "sphere"])
    return ShapeEditor(ckpt, R, num_modes=4, num_samples=4000, mode_range=0.03, progress=False)


def test_no_move_inside_the_ranges_evaluates_the_network_and_every_mesh_is_the_dense_one(editor):
    band = editor.band
    assert band.kind == "full" and band.mode_range == 0.03
    # The bound leaves out part of the grid, so a wrong bound could show up as network evaluations.
    assert 0 < band.blocks < band.grid_blocks
    rng = np.random.default_rng(0)
    model = editor.checkpoint.model
    for _ in range(6):
        for k in range(editor.num_modes):
            editor.set_mode(k, float(rng.uniform(-editor.mode_range, editor.mode_range)))
        update = editor.set_blend(float(rng.uniform(*editor.blend_range)), blend_head=1)
        stats = editor.mesher.last_stats
        assert stats is not None and stats.evaluated_blocks == 0
        dense = extract_mesh(with_head_parameters(model, editor.head, editor.theta()), R)
        assert surface_distances(update.V, update.F, *dense, n=4000, seed=0).chamfer < 1e-6
    editor.undo()


@pytest.fixture(scope="module")
def torus_only(closed_form_model):
    """The closed-form model's torus head alone (one head: no blend)."""
    model = copy.deepcopy(closed_form_model)
    final = nn.Linear(model.final.in_features, 1)
    with torch.no_grad():
        final.weight.copy_(model.final.weight[:1])
        final.bias.copy_(model.final.bias[:1])
    model.final = final
    return Checkpoint(model, head_names=["torus"])


def test_a_budget_that_holds_only_the_projected_band_of_half_the_range_halves_the_sliders(torus_only):
    asked = 0.04
    roomy = ShapeEditor(torus_only, R, num_modes=4, num_samples=4000, mode_range=asked, progress=False)
    mesher = roomy.mesher
    box = roomy.parameter_box()
    full = reachable_blocks(mesher, box)
    half = reachable_blocks(mesher, box.with_amplitudes(box.amplitudes / 2))
    assert roomy.band.kind == "full" and len(full) == roomy.band.blocks and len(half) < len(full)
    assert mesher.basis is not None
    projected_block = mesher.block**3 * mesher.basis.shape[1] * 4
    budget = mesher.corner_features.nbytes + (len(half) + len(full)) // 2 * projected_block
    small = ShapeEditor(
        torus_only, R, num_modes=4, num_samples=4000, mode_range=asked, memory_budget=budget, progress=False
    )
    assert small.band.kind == "projected" and small.mode_range == asked / 2 and small.band.blocks == len(half)
    assert "shrunk" in small.band.note and small.mesher.cache_bytes <= budget
    rng = np.random.default_rng(1)
    model = torus_only.model
    for _ in range(3):
        for k in range(small.num_modes):
            update = small.set_mode(k, float(rng.uniform(-small.mode_range, small.mode_range)))
            stats = small.mesher.last_stats
            assert stats is not None and stats.evaluated_blocks == 0
        dense = extract_mesh(with_head_parameters(model, 0, small.theta()), R)
        assert surface_distances(update.V, update.F, *dense, n=4000, seed=0).chamfer < 1e-6
    # With room again, the band stored after a commit covers the asked range, not the shrunk one.
    small.mesher.memory_budget = roomy.mesher.memory_budget
    small.commit()
    assert small.band.kind == "full" and small.mode_range == asked and small.band.mode_range == asked


def test_the_editor_draws_with_flying_edges_and_exports_lewiners_mesh(editor, tmp_path):
    import trimesh

    assert editor.mesher.marching_cubes == "flying-edges"
    editor.set_mode(0, 0.6 * editor.mode_range)
    model = with_head_parameters(editor.checkpoint.model, editor.head, editor.theta())
    Vd, Fd = extract_mesh(model, R)
    editor.export_mesh(str(tmp_path / "edited.ply"))
    exported = trimesh.load(tmp_path / "edited.ply", process=False)
    V = editor.checkpoint.normalization.to_normalized(np.asarray(exported.vertices))
    # Lewiner's mesh of the same field: the same faces, vertices to float32 rounding of the band's mat-vec.
    assert len(exported.faces) == len(Fd)
    np.testing.assert_array_equal(np.asarray(exported.faces), Fd)
    assert np.abs(V - Vd).max() < 1e-5
    editor.undo()
