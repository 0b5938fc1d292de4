"""Each CLI option with a library counterpart has the library's default: one default per setting.

The table pairs an option (command, destination) with the library parameter it is passed to, or the library
constant that parameter defaults to. An option whose default is None says "the library's default"; the test
then checks the value the command resolves it to, where the command documents one.
"""

import argparse
import inspect

import pytest

from genie_inr.cli.main import build_parser
from genie_inr.edit import DEFAULT_DRAG_RADIUS, ConstrainedEditor, EditSession, edit_to_points
from genie_inr.lift import lift
from genie_inr.mesh import DEFAULT_MEMORY_BUDGET
from genie_inr.metrics import surface_distances
from genie_inr.sampling import DEFAULT_GRAM_SAMPLES
from genie_inr.view import ShapeEditor


def _parameter(function, name):
    return inspect.signature(function).parameters[name].default


#: (command, option destination, the library's default)
PAIRS = [
    ("edit", "n", DEFAULT_GRAM_SAMPLES),
    ("modes", "n", DEFAULT_GRAM_SAMPLES),
    ("space", "n", DEFAULT_GRAM_SAMPLES),
    ("explore", "n", DEFAULT_GRAM_SAMPLES),
    ("edit", "ridge_scale", _parameter(EditSession, "ridge_scale")),
    ("edit", "solver", _parameter(EditSession, "method")),
    ("edit", "keep_weight", _parameter(ConstrainedEditor.drag, "keep_weight")),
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
]

#: Options whose default None means the library's, with the value the command resolves None to.
RESOLVED = [
    ("edit", "radius", DEFAULT_DRAG_RADIUS, _parameter(ConstrainedEditor.drag, "radius")),
    ("view", "memory_budget", None, DEFAULT_MEMORY_BUDGET),
]


def _subparsers(parser, prefix=""):
    found = {}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                found[f"{prefix}{name}"] = sub
                found.update(_subparsers(sub, f"{prefix}{name} "))
    return found


COMMANDS = _subparsers(build_parser())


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
