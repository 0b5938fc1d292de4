"""The editor on a lifted model, in-process: the same shapes as the plain editor, local drags, lifted outputs."""

import numpy as np
import pytest

from genie_inr.checkpoint import Checkpoint, load_checkpoint, save_checkpoint
from genie_inr.errors import GenieInputError
from genie_inr.lift import LiftedModel
from genie_inr.metrics import surface_distances
from genie_inr.model import evaluate_sdf
from genie_inr.view import ShapeEditor
from genie_inr.view.strokes import StrokeSettings

R = 32
# The torus head (major radius 0.55, minor 0.25) crosses the +x axis at x = 0.8.
RAY = ((1.5, 0.0, 0.0), (-1.0, 0.0, 0.0))


def editor(model, lift=None):
    checkpoint = Checkpoint(model, head_names=["torus", "sphere"])
    return ShapeEditor(checkpoint, R, num_modes=3, num_samples=3000, progress=False, lift=lift)


@pytest.fixture(scope="module")
def pair(closed_form_model):
    return editor(closed_form_model), editor(closed_form_model, lift=4)


def chamfer(a, b):
    return surface_distances(a.V, a.F, b.V, b.F, n=3000, seed=0).chamfer


def test_the_lifted_editor_shows_the_plain_shape_and_moves_its_sliders_alike(pair):
    plain, lifted = pair
    plain.reset(), lifted.reset()
    assert isinstance(lifted.checkpoint.model, LiftedModel) and lifted.lifted is not None
    assert np.abs(plain.last_update.V.shape[0] - lifted.last_update.V.shape[0]) <= 2
    assert chamfer(plain.last_update, lifted.last_update) < 1e-5
    # The sliders are the plain modes tiled over the functions: the same field change, so the same mesh.
    a, b = plain.set_mode(0, 0.03), lifted.set_mode(0, 0.03)
    assert chamfer(a, b) < 1e-5 and chamfer(a, plain.reset()) > 1e-3  # and the slider did move the shape


def test_a_lifted_drag_meets_its_handle_and_writes_a_lifted_checkpoint(pair, tmp_path):
    _, lifted = pair
    lifted.reset()
    p = lifted.pick(*RAY)
    assert p is not None
    lifted.begin_stroke(p, StrokeSettings(radius=0.3))
    q = p + np.array([0.05, 0.0, 0.0])
    update = lifted.move_stroke(q)
    assert update.handle_miss is not None and update.handle_miss < 1e-8
    assert update.result.solve == "local" and len(update.result.functions) <= 64
    lifted.end_stroke()
    edited = lifted.edited_checkpoint()
    assert isinstance(edited.model, LiftedModel)
    record = edited.edits[-1]
    assert record["lift"] == {"functions_per_axis": 4, "degree": 2} and record["strokes"][0]["tool"] == "drag"
    path = save_checkpoint(tmp_path / "dragged.safetensors", edited)
    assert abs(evaluate_sdf(load_checkpoint(path).model, q[None])[0, 0]) < 1e-5  # float32 weights
    lifted.export_mesh(str(tmp_path / "dragged.ply"))
    assert (tmp_path / "dragged.ply").stat().st_size > 0


def test_a_lifted_target_edit_and_what_the_lifted_editor_refuses(pair, closed_form_model):
    _, lifted = pair
    lifted.reset()
    proposal = lifted.propose_target("sphere")
    assert 0.0 <= proposal.diagnostics.eta <= 1.0 and proposal.delta.shape == lifted.theta().shape
    lifted.apply_proposal()
    p = lifted.pick(*RAY)
    with pytest.raises(GenieInputError, match="grab brush edits the plain last layer"):
        lifted.begin_stroke(p, StrokeSettings(tool="grab"))
    with pytest.raises(GenieInputError, match="already lifted"):
        ShapeEditor(lifted.checkpoint, R, num_modes=3, num_samples=3000, progress=False, lift=3)
