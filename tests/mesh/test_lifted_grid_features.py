"""A lifted model's grid keeps base features and partition values, and its field is the lifted model's."""

import numpy as np
import pytest
import torch

from genie_inr.errors import GenieInputError
from genie_inr.lift import lift
from genie_inr.mesh import LiftedGridFeatures, grid_features, grid_points
from genie_inr.model import evaluate_sdf, head_parameters


@pytest.mark.parametrize(("cells", "degree"), [(4, 2), (5, 3)])
def test_the_lifted_grid_field_is_the_lifted_model_after_any_edit(closed_form_model, cells, degree):
    lifted = lift(closed_form_model, cells, degree)
    with torch.no_grad():
        lifted.final.weight.add_(
            1e-2 * torch.randn(lifted.final.weight.shape, generator=torch.Generator().manual_seed(0))
        )
        lifted.final.bias.fill_(0.05)
    grid = grid_features(lifted, 20)
    assert isinstance(grid, LiftedGridFeatures) and grid.H.shape == (20**3, 65)
    expected = evaluate_sdf(lifted, grid_points(20))
    for head in (0, 1):
        field = grid.field(head_parameters(lifted, head))
        assert field.shape == (20, 20, 20)
        assert np.abs(field.ravel() - expected[:, head]).max() <= 1e-5 * np.abs(expected[:, head]).max()


def test_the_lifted_grid_is_the_plain_grid_before_an_edit_and_not_much_larger(closed_form_model):
    lifted = lift(closed_form_model, 4)
    plain, grid = grid_features(closed_form_model, 24), grid_features(lifted, 24)
    field = grid.field(head_parameters(lifted, 1))
    assert np.abs(field - plain.field(head_parameters(closed_form_model, 1))).max() <= 1e-5
    assert grid.nbytes <= 1.5 * plain.nbytes
    V0, F0 = plain.mesh(head_parameters(closed_form_model, 0))
    V1, F1 = grid.mesh(head_parameters(lifted, 0))
    assert np.array_equal(F0, F1) and np.abs(V1 - V0).max() <= 1e-5


def test_the_lifted_grid_without_bias_takes_the_edit_vector(closed_form_model):
    lifted = lift(closed_form_model, 3)
    grid = grid_features(lifted, 16, bias=False)
    theta = head_parameters(lifted, 0, bias=False)
    assert np.abs(grid.field(theta) - grid_features(lifted, 16).field(head_parameters(lifted, 0))).max() == 0.0
    with pytest.raises(GenieInputError, match="entries"):
        grid.field(head_parameters(lifted, 0))
