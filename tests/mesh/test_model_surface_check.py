"""A model with no surface in [-1, 1]^3 (no inside, no outside, or only a speck) is refused before any work."""

from __future__ import annotations

import copy

import pytest
import torch
from torch import nn

from genie_inr.checkpoint import Checkpoint, save_checkpoint
from genie_inr.cli import main
from genie_inr.mesh import MIN_SURFACE_EXTENT, NoSurfaceError, inside_extent, require_model_surface
from genie_inr.model import LastLayerModel


class Ball(LastLayerModel):
    """f(x) = |x - c| - r: the exact SDF of a ball, through a one-feature last layer."""

    def __init__(self, radius: float, center: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> None:
        super().__init__()
        self.center = torch.tensor(center)
        self.final = nn.Linear(1, 1)
        with torch.no_grad():
            self.final.weight.fill_(1.0)
            self.final.bias.fill_(-radius)

    def features(self, x: torch.Tensor) -> torch.Tensor:
        return (x - self.center).norm(dim=1, keepdim=True)


@pytest.mark.parametrize("radius", [0.9, 0.3, 0.1])
def test_a_ball_has_a_surface_and_its_inside_spans_its_diameter(radius):
    side, outside = inside_extent(Ball(radius))
    assert outside
    cell = 2.0 / 31  # the first look's grid spacing; the second look's is a quarter of it
    assert 2 * radius - (2 * cell if radius > 0.2 else cell / 2) <= side <= 2 * radius
    require_model_surface(Ball(radius))


def test_a_thin_inside_that_the_coarse_grid_misses_is_found_by_the_second_look():
    # radius 0.02 about the origin, midway between nodes (+-1/31 on each axis): no coarse node is inside
    model = Ball(0.02)
    side, _ = inside_extent(model)
    assert 0.0 < side <= 0.04
    with pytest.raises(NoSurfaceError, match="speck"):
        require_model_surface(model)
    assert side < MIN_SURFACE_EXTENT


@pytest.mark.parametrize(
    ("radius", "message"), [(-0.1, "positive everywhere"), (3.0, "negative everywhere"), (0.03, "speck")]
)
def test_no_inside_no_outside_or_a_speck_is_no_surface(radius, message):
    with pytest.raises(NoSurfaceError, match=message):
        require_model_surface(Ball(radius), what="the ball")


@pytest.fixture(scope="module")
def surfaceless_checkpoint(tmp_path_factory, request):
    fit = request.getfixturevalue("sphere_test_fit")
    model = copy.deepcopy(fit.model)
    with torch.no_grad():
        model.final.weight.zero_()
        model.final.bias.fill_(0.5)
    return save_checkpoint(tmp_path_factory.mktemp("nosurface") / "flat.safetensors", Checkpoint(model))


@pytest.mark.parametrize(
    "argv",
    [
        ["mesh", "{model}", "-o", "{out}/m.ply", "--resolution", "32"],
        ["edit", "{model}", "--amplitudes", "0=0.01", "-o", "{out}/e.safetensors"],
        ["modes", "{model}", "--json", "{out}/m.json"],
        ["space", "{model}", "-o", "{out}/s.safetensors"],
        ["view", "{model}", "--port", "0"],
    ],
    ids=lambda argv: argv[0],
)
def test_every_command_refuses_a_model_with_no_surface_in_one_line(surfaceless_checkpoint, tmp_path, argv, capsys):
    filled = [a.format(model=surfaceless_checkpoint, out=tmp_path) for a in argv]
    assert main(filled) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "has no surface" in err[0] and "positive everywhere" in err[0]
    assert list(tmp_path.iterdir()) == []
