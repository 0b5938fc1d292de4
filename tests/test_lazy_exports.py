"""Lazy package re-exports: every public name resolves, to the object its module defines, and only on first use."""

from __future__ import annotations

import importlib
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import genie_inr
from genie_inr.lazy_exports import exported_names

SRC = Path(genie_inr.__file__).parent
#: Every package whose __init__ lists its exports under ``if TYPE_CHECKING:``.
LAZY_PACKAGES = sorted(
    ".".join(("genie_inr", *init.parent.relative_to(SRC).parts))
    for init in SRC.glob("**/__init__.py")
    if "lazy_exports(__name__, __file__)" in init.read_text(encoding="utf-8")
)


def run_python(code: str, cwd: Path | None = None) -> str:
    done = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, cwd=cwd, timeout=600
    )
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def test_the_top_level_and_the_core_packages_are_lazy() -> None:
    assert {"genie_inr", "genie_inr.mesh", "genie_inr.model", "genie_inr.edit", "genie_inr.studies"} <= set(
        LAZY_PACKAGES
    )


@pytest.mark.parametrize("package", LAZY_PACKAGES)
def test_every_public_name_resolves_to_its_definition_and_is_listed(package: str) -> None:
    module = importlib.import_module(package)
    names = exported_names(package, str(module.__file__))
    assert sorted(module.__all__) == sorted(set(module.__all__))
    missing = [n for n in module.__all__ if n not in names and n != "__version__"]
    assert missing == []
    for name in module.__all__:
        value = getattr(module, name)
        if name in names:
            source, attribute = names[name]
            assert value is getattr(importlib.import_module(source), attribute)
    assert set(module.__all__) <= set(dir(module))


def test_a_constant_is_read_without_its_heavy_module() -> None:
    out = run_python(
        """
        import sys
        import genie_inr.mesh as mesh
        before = [m for m in ("torch", "genie_inr.mesh.extraction") if m in sys.modules]
        resolution = mesh.MIN_RESOLUTION
        middle = [m for m in ("torch", "genie_inr.mesh.extraction") if m in sys.modules]
        mesh.extract_mesh
        after = [m for m in ("torch", "genie_inr.mesh.extraction") if m in sys.modules]
        print(before, resolution, middle, after)
        """
    )
    assert out == "[] 8 [] ['torch', 'genie_inr.mesh.extraction']"


def test_a_name_shared_with_a_submodule_stays_the_exported_object() -> None:
    out = run_python(
        """
        import types
        import genie_inr.model.last_layer  # binds the submodule on the package, as an import does
        from genie_inr.model import last_layer
        import genie_inr.model as model
        print(isinstance(last_layer, types.ModuleType), model.last_layer is last_layer, last_layer.__module__)
        """
    )
    assert out == "False True genie_inr.model.last_layer"


def test_relative_and_renamed_imports_and_submodules(tmp_path: Path) -> None:
    package = tmp_path / "lazypkg"
    package.mkdir()
    (package / "__init__.py").write_text(
        textwrap.dedent(
            """
            from typing import TYPE_CHECKING

            if TYPE_CHECKING:
                from .values import ANSWER as answer
                from lazypkg.values import double
            else:
                from genie_inr.lazy_exports import lazy_exports

                __getattr__, __dir__ = lazy_exports(__name__, __file__)

            __all__ = ["answer", "double"]
            """
        )
    )
    (package / "values.py").write_text("ANSWER = 42\n\n\ndef double(x):\n    return 2 * x\n")
    (package / "extra.py").write_text("NAME = 'extra'\n")
    assert exported_names("lazypkg", str(package / "__init__.py")) == {
        "answer": ("lazypkg.values", "ANSWER"),
        "double": ("lazypkg.values", "double"),
    }
    out = run_python(
        """
        import sys
        import lazypkg
        loaded = "lazypkg.values" in sys.modules
        print(loaded, lazypkg.answer, lazypkg.double(4), lazypkg.extra.NAME, "answer" in dir(lazypkg))
        try:
            lazypkg.nothing
        except AttributeError as exc:
            print(exc)
        """,
        cwd=tmp_path,
    )
    assert out.splitlines() == ["False 42 8 extra True", "module 'lazypkg' has no attribute 'nothing'"]
