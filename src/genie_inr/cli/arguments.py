"""Argument types and the options shared by several subcommands: one definition of each flag.

Flag vocabulary (each meaning has one name everywhere):

- ``--device``: torch device, ``auto`` (cuda when available) by default, on every command that runs a network;
- ``--head H``: the head a command reads or edits; ``--seed``: the seed of every draw;
- ``--n N``: sample points of a Gram or an edit; ``--metric-samples``: points per surface for CD/HD;
- ``--modes I,J,...``: mode indices; ``--num-modes``: how many top modes; ``--amplitudes K=A,...``: mode amplitudes;
- ``--out DIR``: an output folder; ``-o/--output FILE``: an output file; ``--json PATH``: the numbers as JSON;
- ``--memory-budget GIB``: most GiB of cached features.

Every argument is declared from a field of its command's config dataclass (:mod:`genie_inr.configs`), by
:func:`add_config_option` or :func:`add_config_argument`: the field's docstring is the help, its default the
option's default, and the action notes the field it came from (``action.config_field``).

Renamed flags keep their old spelling for one release (:func:`add_renamed_option`): it still parses,
is left out of ``--help``, and prints one deprecation line on stderr.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import functools
import importlib
import inspect
import sys
import textwrap
from collections.abc import Callable, Mapping, Sequence
from types import ModuleType
from typing import TYPE_CHECKING, Any

from genie_inr.configs import shared_options
from genie_inr.errors import GenieInputError
from genie_inr.lift.defaults import DEGREES
from genie_inr.mesh.defaults import MIN_RESOLUTION

if TYPE_CHECKING:
    import torch

    from genie_inr.checkpoint import Checkpoint


def resolution(text: str) -> int:
    """argparse type: a grid resolution of at least MIN_RESOLUTION."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"resolution must be an integer, got '{text}'") from None
    if value < MIN_RESOLUTION:
        raise argparse.ArgumentTypeError(f"resolution must be at least {MIN_RESOLUTION}, got {value}")
    return value


def parse_mode_indices(text: str, flag: str = "--modes") -> list[int]:
    """Return the mode indices of ``I,J,...`` (range checks are the caller's, against the model)."""
    try:
        return [int(k) for k in text.split(",")]
    except ValueError:
        raise GenieInputError(f"{flag} must be comma-separated integers, got '{text}'") from None


def deprecation_warning(old: str, new: str) -> None:
    """Print the one stderr line of a deprecated spelling."""
    print(f"genie-inr: warning: {old} is deprecated and will be removed in 0.3; use {new}", file=sys.stderr, flush=True)


class _StoreWarningOnOldSpelling(argparse.Action):
    """``store``, with a deprecation line when the option was given by one of ``old_spellings``."""

    def __init__(self, option_strings: Sequence[str], dest: str, old_spellings: Sequence[str] = (), **kwargs: Any):
        super().__init__(option_strings, dest, **kwargs)
        self.old_spellings = tuple(old_spellings)

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: Any,
        option_string: str | None = None,
    ) -> None:
        if option_string is not None and option_string in self.old_spellings:
            deprecation_warning(option_string, "/".join(self.option_strings))
        setattr(namespace, self.dest, values)


def renamed_choice(choices: Sequence[str], renamed: Mapping[str, str], flag: str) -> Callable[[str], str]:
    """argparse type: one of ``choices``; an old name in ``renamed`` gives its new name and a deprecation line."""

    def parse(text: str) -> str:
        if text in renamed:
            deprecation_warning(f"{flag} {text}", f"{flag} {renamed[text]}")
            return renamed[text]
        return text

    parse.__name__ = flag.lstrip("-")
    return parse


class _DocValues(dict[str, Any]):
    """What ``{...}`` in a field docstring names: the class module's globals, and ``{mesh.HALVINGS}`` (a package's
    ``defaults`` module, which imports nothing) for the library's values."""

    def __missing__(self, package: str) -> ModuleType:
        return importlib.import_module(f"genie_inr.{package}.defaults")


@functools.cache
def _class_bodies(module: str) -> dict[str, list[ast.stmt]]:
    """Return {class name: its body} for the top-level classes of ``module``, parsed once per module."""
    tree = ast.parse(inspect.getsource(sys.modules[module]))
    return {node.name: node.body for node in tree.body if isinstance(node, ast.ClassDef)}


@functools.cache
def _class_field_docstrings(cls: type) -> dict[str, str]:
    """Return {field: the string literal written under it, on one line} for the body of ``cls`` alone."""
    body = _class_bodies(cls.__module__).get(cls.__qualname__)
    if body is None:  # a class defined inside another or in a function
        body = ast.parse(textwrap.dedent(inspect.getsource(cls))).body[0].body  # type: ignore[attr-defined]
    docs = {}
    for node, after in zip(body, body[1:], strict=False):
        if (
            isinstance(node, ast.AnnAssign)
            and isinstance(node.target, ast.Name)
            and isinstance(after, ast.Expr)
            and isinstance(after.value, ast.Constant)
            and isinstance(after.value.value, str)
        ):
            docs[node.target.id] = " ".join(after.value.value.split())
    return docs


@functools.cache
def _field_docstrings(cls: type) -> dict[str, tuple[str, type]]:
    """Return {field: (its docstring, the class that writes it)} of dataclass ``cls`` and its bases.

    A field's docstring is the one written under it in the nearest class of ``cls.__mro__`` that writes one: a
    command's config inherits the docstrings of the shared options it derives from, and replaces one by
    declaring the field again with its own docstring.
    """
    docs: dict[str, tuple[str, type]] = {}
    for klass in reversed(cls.__mro__):
        if dataclasses.is_dataclass(klass):
            docs.update({name: (doc, klass) for name, doc in _class_field_docstrings(klass).items()})
    return docs


def _field(cls: type, name: str) -> dataclasses.Field[Any]:
    for f in dataclasses.fields(cls):
        if f.name == name:
            return f
    raise ValueError(f"{cls.__name__} has no field {name}")


def field_has_default(cls: type, name: str) -> bool:
    """Whether dataclass field ``name`` of ``cls`` has a default (one without is a required argument)."""
    f = _field(cls, name)
    return f.default is not dataclasses.MISSING or f.default_factory is not dataclasses.MISSING


def field_default(cls: type, name: str) -> Any:
    """Return the default of dataclass field ``name`` of ``cls``."""
    f = _field(cls, name)
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    raise ValueError(f"{cls.__name__}.{name} has no default")


def field_doc(cls: type, name: str) -> str:
    """Return the docstring of field ``name`` of ``cls`` on one line, without its final full stop.

    The docstring is a format string: ``{mesh.MIN_RESOLUTION}`` is that value of ``genie_inr.mesh.defaults`` (any
    package's defaults), ``{NAME}`` a name of the module of the class that writes it, so a help never restates a
    number of the library; a literal brace is written twice.
    """
    found = _field_docstrings(cls).get(name)
    if found is None:
        raise ValueError(f"{cls.__name__}.{name} has no docstring")
    doc, owner = found
    return doc.format_map(_DocValues(vars(sys.modules[owner.__module__]))).rstrip(".")


def _shown_default(value: Any) -> str | None:
    """Return a default as the help shows it, or None for one that says nothing (no value, an unset flag)."""
    if value is None or value is False or (isinstance(value, list | tuple) and not value):
        return None
    if isinstance(value, list | tuple):
        return " ".join(str(v) for v in value)  # as it is typed: one word per value
    return str(value)


def field_help(cls: type, name: str, default: str | None = None) -> str:
    """Return the help of a config field: its docstring in ``cls``, and its default.

    The default shown is ``default`` when given, else the dataclass's; a field with no default, or a default of
    None, False or nothing, shows none.
    """
    doc = field_doc(cls, name)
    if default is None and field_has_default(cls, name):
        default = _shown_default(field_default(cls, name))
    return (doc if default is None else f"{doc} (default {default})").replace("%", "%%")


def _record_config_field(action: argparse.Action, cls: type, name: str, default_text: str | None) -> argparse.Action:
    """Note on ``action`` the config field it was declared from (``tests/cli/test_help_from_configs.py`` reads it)."""
    action.config_field = (cls, name)  # type: ignore[attr-defined]
    action.config_default_text = default_text  # type: ignore[attr-defined]
    return action


def add_config_option(
    parser: argparse.ArgumentParser | argparse._ArgumentGroup,
    flags: str | Sequence[str],
    cls: type,
    name: str,
    default_text: str | None = None,
    **kwargs: Any,
) -> argparse.Action:
    """Add option ``flags`` for field ``name`` of config dataclass ``cls``: help from the field's docstring.

    Without ``default_text`` the option's default is the dataclass's (a field without one is a required option);
    with it, the option defaults to None (the caller fills it in, from a preset, say) and ``default_text`` says
    what that means.
    """
    if default_text is None and field_has_default(cls, name):
        kwargs.setdefault("default", field_default(cls, name))
    flags = (flags,) if isinstance(flags, str) else tuple(flags)
    action = parser.add_argument(*flags, help=field_help(cls, name, default_text), **kwargs)
    return _record_config_field(action, cls, name, default_text)


def add_config_argument(
    parser: argparse.ArgumentParser | argparse._ArgumentGroup, cls: type, name: str, **kwargs: Any
) -> argparse.Action:
    """Add positional ``name`` for field ``name`` of config dataclass ``cls``: help from the field's docstring.

    A field with a default (a positional of ``nargs="*"``) gives its default too.
    """
    if field_has_default(cls, name):
        kwargs.setdefault("default", field_default(cls, name))
    action = parser.add_argument(name, help=field_help(cls, name), **kwargs)
    return _record_config_field(action, cls, name, None)


def add_renamed_option(
    parser: argparse.ArgumentParser | argparse._ArgumentGroup,
    flags: Sequence[str],
    old: Sequence[str],
    cls: type,
    name: str,
    **kwargs: Any,
) -> argparse.Action:
    """Add option ``flags`` for field ``name`` of ``cls`` that also parses its ``old`` spellings, which print a
    deprecation line.

    The old spellings are left out of ``--help`` (the help text names them) and share the new
    option's destination, requirement and mutual exclusions.
    """
    action = add_config_option(
        parser, (*flags, *old), cls, name, action=_StoreWarningOnOldSpelling, old_spellings=tuple(old), **kwargs
    )
    action.option_strings = list(flags)
    if action.help is not None:
        action.help += f"; formerly {', '.join(old)} (deprecated)"
    return action


def add_model_argument(parser: argparse.ArgumentParser, cls: type[shared_options.ModelOption]) -> None:
    """Add the positional MODEL: a checkpoint or a bundled model's name."""
    add_config_argument(parser, cls, "model", metavar="MODEL")


def add_output_option(parser: argparse.ArgumentParser, cls: type[shared_options.OutputOption], metavar: str) -> None:
    """Add the required ``-o/--output FILE``, the command's one output file."""
    add_config_option(parser, ("-o", "--output"), cls, "output", required=True, metavar=metavar)


def add_scale_option(
    parser: argparse.ArgumentParser, cls: type[shared_options.ScaleOption], scales: Mapping[str, object]
) -> None:
    """Add ``--scale`` among the study's named ``scales``; the old name ``cpu`` of quick is deprecated."""
    renamed = {"cpu": "quick"}
    parse = renamed_choice(tuple(scales), renamed, "--scale")
    action = add_config_option(parser, "--scale", cls, "scale", type=parse, choices=tuple(scales))
    action.renamed_choices = renamed  # type: ignore[attr-defined]
    action.help = f"{action.help}; " + ", ".join(
        f"{old} is the deprecated name of {new}" for old, new in renamed.items()
    )


def add_json_option(parser: argparse.ArgumentParser, cls: type[shared_options.JsonOption]) -> None:
    """Add ``--json PATH``."""
    add_config_option(parser, "--json", cls, "json", metavar="PATH")


def add_device_option(parser: argparse.ArgumentParser, cls: type[shared_options.DeviceOption]) -> None:
    """Add ``--device``; :func:`genie_inr.cli.main.main` resolves it before the command runs."""
    add_config_option(parser, "--device", cls, "device")


def add_head_option(parser: argparse.ArgumentParser, cls: type[shared_options.HeadOption]) -> None:
    """Add ``--head H``."""
    add_config_option(parser, "--head", cls, "head", type=int, metavar="H")


def add_seed_option(parser: argparse.ArgumentParser, cls: type) -> None:
    """Add ``--seed`` for the ``seed`` field of ``cls`` (a :class:`SeedOption`, or a config with its own seed)."""
    add_config_option(parser, "--seed", cls, "seed", type=int)


def add_memory_budget_option(parser: argparse.ArgumentParser, cls: type[shared_options.MemoryBudgetOption]) -> None:
    """Add ``--memory-budget GIB``; read it with :func:`memory_budget_bytes`."""
    add_config_option(parser, "--memory-budget", cls, "memory_budget", type=float, metavar="GIB")


def add_out_folder_option(
    parser: argparse.ArgumentParser, cls: type[shared_options.OutFolderOption], required: bool = False
) -> None:
    """Add ``--out DIR``, the output folder (its default is the command's, or none when ``required``)."""
    add_config_option(parser, "--out", cls, "out", required=required, metavar="DIR")


def add_up_option(parser: argparse.ArgumentParser, cls: type[shared_options.UpOption]) -> None:
    """Add ``--up``, the axis a picture draws pointing up."""
    add_config_option(parser, "--up", cls, "up", choices=shared_options.AXES)


def memory_budget_bytes(args: argparse.Namespace) -> int:
    """Return ``--memory-budget`` in bytes after checking it is positive."""
    if not args.memory_budget > 0:
        raise GenieInputError(f"--memory-budget must be positive, got {args.memory_budget}")
    return int(args.memory_budget * 1024**3)


def load_checkpoint_head(path: str, head: int, device: str | torch.device = "cpu") -> Checkpoint:
    """Load the checkpoint at ``path`` onto ``device``; check that ``head`` is one of its heads and has a surface."""
    from genie_inr.checkpoint import load_checkpoint, model_path
    from genie_inr.mesh import require_model_surface

    ckpt = load_checkpoint(model_path(path), device=device)
    K = ckpt.model.num_heads
    if not 0 <= head < K:
        raise GenieInputError(f"head {head} out of range: {path} has {K} heads (0..{K - 1})")
    require_model_surface(ckpt.model, head, what=str(path))
    return ckpt


def resolve_device(name: str | torch.device) -> torch.device:
    """Return the torch device for ``--device``: auto, cpu, cuda, cuda:N or mps (see ``compute_device``)."""
    from genie_inr.devices import compute_device

    try:
        return compute_device(name)
    except GenieInputError as exc:
        raise GenieInputError(f"--device: {exc}") from None


def add_lift_options(parser: argparse.ArgumentParser, cls: type[shared_options.LiftOptions]) -> None:
    """Add --lift M and --lift-degree."""
    add_config_option(parser, "--lift", cls, "lift", type=int, metavar="M")
    add_config_option(parser, "--lift-degree", cls, "lift_degree", type=int, choices=DEGREES)
