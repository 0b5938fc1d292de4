"""Each CLI option with a library counterpart has the library's default: one default per setting.

The table pairs an option (command, destination) with the library parameter it is passed to, or the library
constant that parameter defaults to. An option whose default is None says "the library's default"; the test
then checks the value the command resolves it to, where the command documents one.
"""

import argparse
import inspect

import pytest
from subcommand_parsers import subcommand_parsers

from genie_inr.cli.main import build_parser
from genie_inr.deform import Deformation
from genie_inr.edit import DEFAULT_DRAG_RADIUS, ConstrainedEditor, EditSession, KeepSettings, edit_to_points
from genie_inr.families import family_training_shapes
from genie_inr.lift import lift
from genie_inr.mesh import DEFAULT_MEMORY_BUDGET, clean_mode_meshes, extract_mesh
from genie_inr.metrics import surface_distances
from genie_inr.render import render_meshes
from genie_inr.sampling import DEFAULT_GRAM_SAMPLES
from genie_inr.studies import (
    ear_edit_models,
    run_architecture_study,
    run_in_span_study,
    run_mode_gallery,
    run_stability_study,
)
from genie_inr.studies.design_exploration import explore_design_space
from genie_inr.view import EditorServer, ShapeEditor


def _parameter(function, name):
    return inspect.signature(function).parameters[name].default


#: (command, option destination, the library's default)
PAIRS = [
    ("modes", "n", DEFAULT_GRAM_SAMPLES),
    ("space", "n", DEFAULT_GRAM_SAMPLES),
    ("explore", "n", DEFAULT_GRAM_SAMPLES),
    ("edit", "ridge_scale", _parameter(EditSession, "ridge_scale")),
    ("edit", "solver", _parameter(EditSession, "method")),
    ("edit", "keep_weight", _parameter(KeepSettings, "keep_weight")),
    ("edit", "brush_target", _parameter(ConstrainedEditor.brush, "order")),
    ("edit", "smoothness", _parameter(edit_to_points, "smoothness")),
    ("edit", "tolerance", _parameter(edit_to_points, "tolerance")),
    ("edit", "normal_offset", _parameter(edit_to_points, "offset")),
    ("edit", "lift_degree", _parameter(lift, "degree")),
    ("lift", "degree", _parameter(lift, "degree")),
    ("view", "resolution", _parameter(ShapeEditor, "resolution")),
    ("view", "num_modes", _parameter(ShapeEditor, "num_modes")),
    ("view", "marching_cubes", _parameter(ShapeEditor, "marching_cubes")),
    ("view", "lift_degree", _parameter(ShapeEditor, "lift_degree")),
    ("metrics", "metric_samples", _parameter(surface_distances, "n")),
    ("fit", "amplitude", _parameter(family_training_shapes, "amplitude")),
    ("mesh", "resolution", _parameter(extract_mesh, "resolution")),
    ("modes", "amplitude", _parameter(clean_mode_meshes, "amplitude")),
    ("edit", "poisson_ratio", _parameter(Deformation, "poisson_ratio")),
    ("deform", "poisson_ratio", _parameter(Deformation, "poisson_ratio")),
    ("render", "size", _parameter(render_meshes, "panel_size")),
    ("render", "up", _parameter(render_meshes, "up")),
    ("explore", "samples", _parameter(explore_design_space, "samples")),
    ("explore", "sigma", _parameter(explore_design_space, "sigma")),
    ("explore", "resolution", _parameter(explore_design_space, "resolution")),
    ("explore", "up", _parameter(explore_design_space, "up")),
    ("view", "port", _parameter(EditorServer, "port")),
    ("view", "host", _parameter(EditorServer, "host")),
    ("study architectures", "shape", _parameter(run_architecture_study, "shape_name")),
    ("study compare", "fit_steps", _parameter(ear_edit_models, "steps")),
    ("study stability", "bias", _parameter(run_stability_study, "bias")),
    ("study modes", "amplitude", _parameter(run_mode_gallery, "amplitude")),
    ("study modes", "n", _parameter(run_mode_gallery, "n")),
    ("study modes", "resolution", _parameter(run_mode_gallery, "resolution")),
    ("study modes", "up", _parameter(run_mode_gallery, "up")),
    ("study in-span", "edits", _parameter(run_in_span_study, "edits")),
    ("study in-span", "modes_per_edit", _parameter(run_in_span_study, "modes_per_edit")),
    ("study in-span", "max_mode", _parameter(run_in_span_study, "max_mode")),
    ("study in-span", "amplitude", _parameter(run_in_span_study, "amplitude")),
    ("study in-span", "n", _parameter(run_in_span_study, "n")),
    ("study in-span", "resolution", _parameter(run_in_span_study, "resolution")),
]

#: Options whose default None means the library's, with the value the command resolves None to.
RESOLVED = [
    ("edit", "radius", DEFAULT_DRAG_RADIUS, _parameter(ConstrainedEditor.drag, "radius")),
    ("view", "memory_budget", None, DEFAULT_MEMORY_BUDGET),
]


def test_the_edit_sample_count_defers_to_the_plain_and_the_lifted_defaults():
    from genie_inr.lift import DEFAULT_LIFTED_SAMPLES

    action = next(a for a in COMMANDS["edit"]._actions if a.dest == "n")
    assert action.default is None
    assert f"default {DEFAULT_GRAM_SAMPLES}; a lifted model's {DEFAULT_LIFTED_SAMPLES}" in action.help


COMMANDS = subcommand_parsers(build_parser())


def _default(command, dest):
    return next(a.default for a in COMMANDS[command]._actions if a.dest == dest)


@pytest.mark.parametrize(("command", "dest", "library"), PAIRS, ids=[f"{c} {d}" for c, d, _ in PAIRS])
def test_a_cli_default_is_the_library_default(command, dest, library):
    assert _default(command, dest) == library


def test_options_that_defer_to_the_library_resolve_to_its_default():
    from genie_inr.cli.arguments import memory_budget_bytes

    assert _default("edit", "radius") is None and RESOLVED[0][2] == RESOLVED[0][3]
    namespace = argparse.Namespace(memory_budget=_default("view", "memory_budget"))
    assert memory_budget_bytes(namespace) == DEFAULT_MEMORY_BUDGET
