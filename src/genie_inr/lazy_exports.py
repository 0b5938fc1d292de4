"""Package re-exports imported on first use (PEP 562), so ``import genie_inr`` and ``genie-inr --help`` stay cheap.

A package's ``__init__.py`` lists its public names as ordinary imports under ``if TYPE_CHECKING:``, where
readers and type checkers see them, and hands its ``__getattr__`` and ``__dir__`` to :func:`lazy_exports`
in the ``else`` branch::

    from typing import TYPE_CHECKING

    if TYPE_CHECKING:
        from genie_inr.mesh.extraction import MIN_RESOLUTION, extract_mesh
    else:
        from genie_inr.lazy_exports import lazy_exports

        __getattr__, __dir__ = lazy_exports(__name__, __file__)

    __all__ = ["MIN_RESOLUTION", "extract_mesh"]

Those import lines are the one list of names: :func:`exported_names` reads them from the file. The module
that defines a name (and with it torch, trimesh or matplotlib) is imported the first time the name is
used, ``from genie_inr.mesh import extract_mesh`` included; the value is then kept on the package. Submodules
are reached as before (``genie_inr.mesh.narrow_band``). A public name that is also a submodule's name
(``genie_inr.model.last_layer``) stays the exported object once that submodule is imported, as with eager
imports.
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import sys
from collections.abc import Callable
from pathlib import Path
from types import ModuleType


def exported_names(package: str, init_file: str) -> dict[str, tuple[str, str]]:
    """Return {public name: (module, attribute)} of the imports under ``if TYPE_CHECKING:`` in ``init_file``.

    Relative imports (``from .extraction import x``) are resolved against ``package``.
    """
    tree = ast.parse(Path(init_file).read_text(encoding="utf-8"), init_file)
    names: dict[str, tuple[str, str]] = {}
    for node in tree.body:
        if not (isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING"):
            continue
        for statement in node.body:
            if isinstance(statement, ast.ImportFrom):
                module = importlib.util.resolve_name("." * statement.level + (statement.module or ""), package)
                for alias in statement.names:
                    names[alias.asname or alias.name] = (module, alias.name)
    return names


def lazy_exports(package: str, init_file: str) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """Return the ``__getattr__`` and ``__dir__`` of ``package``, which import its exported names on first use."""
    names = exported_names(package, init_file)

    class LazyPackage(ModuleType):
        def __setattr__(self, name: str, value: object) -> None:
            # The import system binds each submodule on its package when it is first imported; eager imports in
            # __init__ then bound the exported object of the same name over it. Leaving the name to __getattr__
            # does the same.
            if name in names and isinstance(value, ModuleType) and value.__name__ == f"{package}.{name}":
                return
            super().__setattr__(name, value)

    module = sys.modules[package]
    module.__class__ = LazyPackage

    def __getattr__(name: str) -> object:
        if name in names:
            source, attribute = names[name]
            value = getattr(importlib.import_module(source), attribute)
        elif not name.startswith("__") and importlib.util.find_spec(f"{package}.{name}") is not None:
            value = importlib.import_module(f"{package}.{name}")
        else:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        ModuleType.__setattr__(module, name, value)
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(module)) | set(names))

    return __getattr__, __dir__
