"""The editor tests' shared server: the two-head closed-form model (torus, sphere) behind an EditorServer.

A test module that uses ``server`` or ``fresh`` sets ``R`` (the grid) and ``NUM_MODES`` (the sliders).
"""

import pytest

from genie_inr.checkpoint import Checkpoint
from genie_inr.view import EditorServer, ShapeEditor


@pytest.fixture(scope="module")
def server(request, closed_form_model, tmp_path_factory):
    """One EditorServer per module (port 0, its own working folder), at the module's R and NUM_MODES."""
    editor = ShapeEditor(
        Checkpoint(closed_form_model, head_names=["torus", "sphere"]),
        request.module.R,
        num_modes=request.module.NUM_MODES,
        num_samples=4000,
    )
    srv = EditorServer(editor, port=0, root=tmp_path_factory.mktemp("editor-root"))
    yield srv
    srv.stop()


@pytest.fixture()
def fresh(server):
    """The module's server, reset to the base shape."""
    server.reset()
    return server
