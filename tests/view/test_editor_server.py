import numpy as np
import pytest

from genie_inr.checkpoint import Checkpoint, load_checkpoint
from genie_inr.errors import GenieInputError
from genie_inr.mesh import NarrowBandMesher
from genie_inr.metrics import surface_distances
from genie_inr.model import head_parameters
from genie_inr.shapes import load_mesh, save_mesh
from genie_inr.view import EditorServer, ShapeEditor

R = 40
NUM_MODES = 4


def chamfer(a, b):
    return surface_distances(a[0], a[1], b[0], b[1], n=3000, seed=0).chamfer


def test_a_slider_move_gives_a_new_mesh_and_undo_restores_the_base(fresh):
    base = fresh.editor.last_update
    version = fresh.mesh_version
    update = fresh.set_mode(0, 0.03)
    assert fresh.mesh_version == version + 1
    assert chamfer((base.V, base.F), (update.V, update.F)) > 1e-3
    assert "re-mesh" in fresh.status_text
    fresh.settle()  # the Chamfer distance to the base comes once the moves pause
    assert "CD vs base" in fresh.status_text
    # The mesh is the band mesher's mesh of theta + 0.03 v_0 / rms_0, computed independently.
    ed = fresh.editor
    theta = head_parameters(ed.checkpoint.model, 0) + 0.03 * ed.session.modes.vectors[:, 0] / ed.session.modes.mode_rms(
        0
    )
    expected = NarrowBandMesher(ed.checkpoint.model, R).mesh(theta)
    assert chamfer((update.V, update.F), expected) < 1e-6
    restored = fresh.undo()
    np.testing.assert_allclose(restored.V, base.V, atol=1e-6)
    np.testing.assert_array_equal(restored.F, base.F)


def test_blend_t_1_is_the_other_head_and_t_out_of_range_is_refused(fresh):
    update = fresh.set_blend(1.0, blend_head=1)
    sphere = NarrowBandMesher(fresh.editor.checkpoint.model, R).mesh(head_parameters(fresh.editor.checkpoint.model, 1))
    assert chamfer((update.V, update.F), sphere) < 1e-6
    with pytest.raises(GenieInputError, match="blend weight"):
        fresh.set_blend(1.6)


def test_target_edit_reports_eta_before_applying_and_moves_toward_the_target(fresh):
    tmp_path = fresh.folder.root
    model = fresh.editor.checkpoint.model
    target = NarrowBandMesher(model, R).mesh(head_parameters(model, 1))  # the sphere head: in span
    path = tmp_path / "sphere.ply"
    save_mesh(path, *target)
    before = fresh.editor.last_update
    eta = fresh.propose_target(str(path))
    assert 0.9 < eta <= 1.0 + 1e-9
    assert "not applied yet" in fresh.status_text
    assert fresh.editor.last_update is before  # nothing applied yet
    after = fresh.apply_proposal()
    assert chamfer((after.V, after.F), target) < 0.2 * chamfer((before.V, before.F), target)
    # Save and export what is shown: the saved checkpoint meshes the same, the export reads back.
    saved = load_checkpoint(fresh.save(str(tmp_path / "edited.safetensors")))
    record = saved.edits[-1]
    assert record["tool"] == "view" and record["target"].startswith("mesh ") and record["n"] > 0
    assert record["diagnostics"]["eta"] == pytest.approx(eta, rel=1e-12)  # the solve's own report, nested once
    resaved = NarrowBandMesher(saved.model, R).mesh(head_parameters(saved.model, 0))
    assert chamfer((after.V, after.F), resaved) < 1e-6
    fresh.export(str(tmp_path / "edited.obj"))
    V, F = load_mesh(tmp_path / "edited.obj")
    assert (len(V), len(F)) == (len(after.V), len(after.F))


def test_bad_input_shows_a_one_line_error(fresh):
    tmp_path = fresh.folder.root
    with pytest.raises(GenieInputError, match="not found|no such|does not exist"):
        fresh.propose_target(str(tmp_path / "missing.ply"))
    with pytest.raises(GenieInputError, match="no target edit"):
        fresh.apply_proposal()
    fresh._guarded(fresh.apply_proposal)
    assert "**error:** no target edit" in fresh.status_text
    with pytest.raises(GenieInputError, match=r"\.ply or \.obj"):
        fresh.export(str(tmp_path / "mesh.txt"))


def test_a_chamfer_distance_that_comes_after_stop_is_not_posted(closed_form_model, tmp_path):
    editor = ShapeEditor(Checkpoint(closed_form_model, head_names=["torus", "sphere"]), 24, 2, num_samples=2000)
    srv = EditorServer(editor, port=0, root=tmp_path)
    srv.set_mode(0, 0.01)  # schedules the deferred Chamfer distance
    version, status = srv.mesh_version, srv.status_text
    srv.stop()
    srv._post_chamfer(version)  # what a timer already past its cancel point would run
    assert srv.status_text == status
