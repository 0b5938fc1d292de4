"""The lifted-edit study at toy scale: every method and edit measured, the lift's span holding the plain one."""

from dataclasses import replace

import numpy as np

from genie_inr.shapes import make_shape
from genie_inr.studies import (
    LIFTED_SCALES,
    hessian_norms,
    lifted_study_markdown,
    run_lifted_study,
    squeezed_shape,
)


def test_hessian_norms_are_exact_for_a_quadratic():
    A = np.array([[2.0, 0.5, 0.0], [0.5, -1.0, 0.3], [0.0, 0.3, 4.0]])
    points = np.random.default_rng(0).uniform(-1, 1, (20, 3))
    norms = hessian_norms(lambda P: 0.5 * np.einsum("ij,jk,ik->i", P, A, P), points, 0.01)
    assert np.allclose(norms, np.linalg.norm(A), rtol=1e-8)


def test_squeezed_shape_scales_the_height_only():
    shape = make_shape("sphere")
    squeezed = squeezed_shape(shape, 0.9)
    assert np.array_equal(squeezed.V[:, [0, 2]], shape.V[:, [0, 2]]) and np.allclose(
        squeezed.V[:, 1], 0.9 * shape.V[:, 1]
    )


def test_the_study_measures_every_method_and_edit(small_sphere_model):
    scale = replace(LIFTED_SCALES["test"], cells=(3, 4))
    sphere = make_shape("sphere")
    result = run_lifted_study(small_sphere_model, sphere, None, scale)
    every_edit = ("ear drag", "ear drag + keep-volume", "squeeze")
    assert [(r.method, r.edit) for r in result.rows] == [
        *[("plain", edit) for edit in every_edit],
        ("GD-SDF (last)", "squeeze"),
        *[(method, edit) for method in ("lifted m=3", "lifted m=4") for edit in every_edit],
    ]
    rows = {(r.method, r.edit): r for r in result.rows}
    for (_, edit), r in rows.items():
        assert r.held_out_rmse is not None and np.isfinite(r.held_out_rmse)
        assert r.roughness is not None and r.roughness >= 0.0 and r.eta is not None and 0.0 < r.eta <= 1.0 + 1e-9
        if edit == "squeeze":
            assert r.chamfer is not None and r.hausdorff is not None and r.hausdorff >= r.chamfer / 2 and r.pieces >= 1
        else:
            assert r.handle_miss is not None and r.far_mean_motion is not None and r.far_max_motion >= r.far_mean_motion
    # The lifted span holds the plain span (all w_k equal), so a lift fits the squeeze at least as well.
    assert rows[("lifted m=4", "squeeze")].eta >= rows[("plain", "squeeze")].eta - 1e-6
    assert rows[("lifted m=3", "squeeze")].unknowns == 27 * 17 and rows[("plain", "squeeze")].unknowns == 17
    assert rows[("lifted m=4", "ear drag")].unknowns < 64 * 17  # the local solve frees only the functions near it
    assert abs(rows[("plain", "ear drag + keep-volume")].volume_change_relative) < abs(
        rows[("plain", "ear drag")].volume_change_relative
    )
    assert result.drag_target_roughness > 0.0
    # GD-SDF (last) moves the same 17 head parameters toward the same target: the target's eta is the plain span's.
    gradient = rows[("GD-SDF (last)", "squeeze")]
    assert gradient.unknowns == 17 and gradient.eta == rows[("plain", "squeeze")].eta
    assert gradient.seconds_solve is not None and gradient.seconds_solve > 0.0
    text = lifted_study_markdown(result)
    assert text.count("| lifted m=4 |") == 3 and text.count("| GD-SDF (last) |") == 1 and "squeeze" in text.lower()
    assert result.to_dict()["rows"][0]["method"] == "plain"
