"""Shared fixtures: small meshes, a tiny trained model, where the authors' released models are, the README runner."""

from __future__ import annotations

import importlib.util
import os
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import torch
import trimesh
from hypothesis import settings

from genie_inr.gram import feature_matrix
from genie_inr.model import Siren, SirenConfig
from genie_inr.shapes import make_shape, sphere_sdf, torus_sdf
from genie_inr.training import FitResult, fit_sdf, resolve_fit_config

# Property tests draw the same examples on every run (a CI run cannot fail on a draw no earlier run made);
# HYPOTHESIS_PROFILE=explore draws new ones, for a search by hand.
settings.register_profile("ci", derandomize=True, print_blob=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture(scope="session")
def sphere_mesh() -> tuple[np.ndarray, np.ndarray]:
    m = trimesh.creation.icosphere(subdivisions=5, radius=0.9)
    return np.asarray(m.vertices), np.asarray(m.faces)


def pytest_configure(config: pytest.Config) -> None:
    """Run the suite under the CLI's thread policy (free cores, or OMP_NUM_THREADS / GENIE_INR_THREADS when set).

    Torch's default, one thread per core, thrashes when the cores are shared (docs/benchmarks.md). Under
    pytest-xdist each worker takes its share of the usable cores instead of measuring the others, which are
    busy or idle by chance at that moment (the workers start together).
    """
    from genie_inr.threads import THREADS_VARIABLE, apply_thread_policy, usable_cores

    workers = int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1"))
    fixed = any(os.environ.get(name, "").strip() for name in (THREADS_VARIABLE, "OMP_NUM_THREADS", "MKL_NUM_THREADS"))
    apply_thread_policy(max(1, usable_cores() // workers) if workers > 1 and not fixed else None)


@pytest.fixture(scope="session")
def sphere_test_fit() -> FitResult:
    """The test preset's sphere fit (4 x 64 SIREN, 300 steps, seed 0), fitted once per session. Read only."""
    return fit_sdf([make_shape("sphere")], resolve_fit_config("test"), progress=False)


@pytest.fixture()
def tiny_model() -> Siren:
    torch.manual_seed(0)
    return Siren(SirenConfig(hidden_dim=16, hidden_layers=3, skip_in=(2,), out_dim=2))


def closed_form_siren(
    config: SirenConfig, num_points: int, sdfs: Callable[[np.ndarray], np.ndarray], seed: int = 0
) -> Siren:
    """A SIREN of ``config`` at seed ``seed`` whose last layer is the least-squares fit (ridge 1e-8) of ``sdfs``.

    ``sdfs`` maps points (n, 3) to targets (n, heads), fitted at ``num_points`` uniform points of [-1, 1]^3: a
    trained-like model in milliseconds.
    """
    torch.manual_seed(seed)
    model = Siren(config)
    X = np.random.default_rng(seed).uniform(-1, 1, size=(num_points, 3))
    H = feature_matrix(model, X)
    Y = sdfs(X)
    theta = np.linalg.solve(H.T @ H + 1e-8 * np.eye(H.shape[1]), H.T @ Y)
    with torch.no_grad():
        model.final.weight.copy_(torch.from_numpy(theta[:-1].T).float())
        model.final.bias.copy_(torch.from_numpy(theta[-1]).float())
    return model.eval()


@pytest.fixture(scope="session")
def closed_form_model() -> Siren:
    """A two-head SIREN whose last layer is fitted in closed form: head 0 a torus SDF, head 1 a sphere of radius 0.6.

    A trained-like model in milliseconds (least squares on 6,000 uniform points).
    """
    config = SirenConfig(hidden_dim=64, hidden_layers=3, skip_in=(2,), out_dim=2, w0=6.0, w0_hidden=6.0)
    return closed_form_siren(config, 6000, lambda X: np.stack([torus_sdf(X, 0.55, 0.25), sphere_sdf(X, 0.6)], axis=1))


@pytest.fixture(scope="session")
def small_sphere_model() -> Siren:
    """16 features, last layer least-squares fitted to the SDF of a sphere of radius 0.6 (its surface lies within
    0.48..0.69 of the origin). Read only."""
    config = SirenConfig(hidden_dim=16, hidden_layers=2, skip_in=(), out_dim=1, w0=2.0, w0_hidden=2.0)
    return closed_form_siren(config, 4000, lambda X: sphere_sdf(X, 0.6)[:, None])


@pytest.fixture(scope="session")
def shared_models() -> Path:
    """The folder of the authors' released models: ``shared/models`` beside the checkout (absent elsewhere)."""
    return Path(__file__).resolve().parents[2] / "shared" / "models"


@pytest.fixture(scope="session")
def authors_model(shared_models: Path) -> Path | None:
    """The authors' released two-head bunny model (JSON), or None where ``shared/models`` does not hold it."""
    path = shared_models / "bunny_ear_movement_two_head.json"
    return path if path.is_file() else None


def _png(path: Path) -> np.ndarray:
    from PIL import Image

    with Image.open(path) as img:
        return np.asarray(img.convert("RGB"), dtype=np.int64)


@pytest.fixture(scope="session")
def assert_mesh_picture():
    """Return ``check(path, panels, panel_size, columns=None)`` for a PNG of :func:`genie_inr.render.render_meshes`.

    It asserts the picture is the grid of ``panels`` square panels (``columns`` per row, default all
    in one row) and that every panel shows a mesh: between 8% and 92% of its pixels differ from
    the background.
    """
    from matplotlib.colors import to_rgb

    from genie_inr.render.pictures import BACKGROUND

    background = np.round(np.asarray(to_rgb(BACKGROUND)) * 255).astype(np.int64)

    def check(path: Path, panels: int, panel_size: int, columns: int | None = None) -> None:
        img = _png(path)
        cols = panels if columns is None else min(columns, panels)
        rows = -(-panels // cols)
        assert img.shape == (rows * panel_size, cols * panel_size, 3), path
        for i in range(panels):
            r, c = divmod(i, cols)
            panel = img[r * panel_size : (r + 1) * panel_size, c * panel_size : (c + 1) * panel_size]
            covered = float(np.mean(np.any(np.abs(panel - background) > 8, axis=-1)))
            assert 0.08 < covered < 0.92, f"{path.name} panel {i}: {covered:.1%} of it is not background"

    return check


@pytest.fixture(scope="session")
def assert_chart_picture():
    """Return ``check(path, width, height)`` for a matplotlib chart saved as PNG.

    It asserts the size in pixels and that the chart is not blank: at least 2% of its pixels differ
    from the corner's (the figure's background) and it holds at least 4 colours (axes, text, lines).
    """

    def check(path: Path, width: int, height: int) -> None:
        img = _png(path)
        assert img.shape == (height, width, 3), path
        drawn = float(np.mean(np.any(np.abs(img - img[0, 0]) > 8, axis=-1)))
        assert drawn > 0.02, f"{path.name}: only {drawn:.1%} of it is drawn"
        assert len(np.unique(img.reshape(-1, 3), axis=0)) >= 4, path

    return check


@pytest.fixture(scope="session")
def short_sphere_fit(tmp_path_factory) -> Path:
    """A sphere checkpoint from 150 test-preset steps of ``genie-inr fit``: enough surface for drags and lifts."""
    from genie_inr.cli import main

    path = tmp_path_factory.mktemp("sphere-fit") / "sphere.safetensors"
    argv = ["fit", "sphere", "-o", str(path), "--preset", "test", "--no-progress", "--steps", "150"]
    assert main(argv) == 0
    return path


@pytest.fixture(scope="session")
def runner():
    """``scripts/run_readme_commands.py`` imported as a module (it is a script, not part of the package)."""
    path = Path(__file__).resolve().parents[1] / "scripts" / "run_readme_commands.py"
    spec = importlib.util.spec_from_file_location("run_readme_commands", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module
