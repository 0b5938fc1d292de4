"""Argument types and the options shared by several subcommands: one definition of each flag.

Flag vocabulary (each meaning has one name everywhere):

- ``--device``: torch device, ``auto`` (cuda when available) by default, on every command that runs a network;
- ``--head H``: the head a command reads or edits; ``--seed``: the seed of every draw;
- ``--n N``: sample points of a Gram or an edit; ``--metric-samples``: points per surface for CD/HD;
- ``--modes I,J,...``: mode indices; ``--num-modes``: how many top modes; ``--amplitudes K=A,...``: mode amplitudes;
- ``--out DIR``: an output folder; ``-o/--output FILE``: an output file; ``--json PATH``: the numbers as JSON;
- ``--memory-budget GIB``: most GiB of cached features.

Renamed flags keep their old spelling for one release (:func:`add_renamed_option`): it still parses,
is left out of ``--help``, and prints one deprecation line on stderr.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import functools
import inspect
import sys
import textwrap
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

from genie_inr.errors import GenieInputError
from genie_inr.lift.defaults import DEFAULT_DEGREE, DEGREES, MAX_FUNCTIONS_PER_AXIS
from genie_inr.mesh.defaults import DEFAULT_MEMORY_BUDGET, MIN_RESOLUTION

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


def add_renamed_option(
    parser: argparse.ArgumentParser | argparse._ArgumentGroup,
    flags: Sequence[str],
    old: Sequence[str],
    **kwargs: Any,
) -> argparse.Action:
    """Add option ``flags`` that also parses its ``old`` spellings, which print a deprecation line.

    The old spellings are left out of ``--help`` (the help text names them) and share the new
    option's destination, requirement and mutual exclusions.
    """
    action = parser.add_argument(*flags, *old, action=_StoreWarningOnOldSpelling, old_spellings=tuple(old), **kwargs)
    action.option_strings = list(flags)
    if action.help is not None:
        action.help += f"; formerly {', '.join(old)} (deprecated)"
    return action


def renamed_choice(choices: Sequence[str], renamed: Mapping[str, str], flag: str) -> Callable[[str], str]:
    """argparse type: one of ``choices``; an old name in ``renamed`` gives its new name and a deprecation line."""

    def parse(text: str) -> str:
        if text in renamed:
            deprecation_warning(f"{flag} {text}", f"{flag} {renamed[text]}")
            return renamed[text]
        return text

    parse.__name__ = flag.lstrip("-")
    return parse


@functools.cache
def _field_docstrings(cls: type) -> dict[str, str]:
    """Return {field: the string literal written under it} for the class body of ``cls``."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    body = tree.body[0].body  # type: ignore[attr-defined]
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


def field_default(cls: type, name: str) -> Any:
    """Return the default of dataclass field ``name`` of ``cls``."""
    for f in dataclasses.fields(cls):
        if f.name == name:
            if f.default is not dataclasses.MISSING:
                return f.default
            if f.default_factory is not dataclasses.MISSING:
                return f.default_factory()
            raise ValueError(f"{cls.__name__}.{name} has no default")
    raise ValueError(f"{cls.__name__} has no field {name}")


def field_doc(cls: type, name: str) -> str:
    """Return the docstring of field ``name`` of ``cls`` on one line, without its final full stop."""
    doc = _field_docstrings(cls).get(name)
    if doc is None:
        raise ValueError(f"{cls.__name__}.{name} has no docstring")
    return doc.rstrip(".")


def field_help(cls: type, name: str, default: str | None = None) -> str:
    """Return the help of a config field: its docstring in ``cls``, and its default (the dataclass's unless given)."""
    doc = field_doc(cls, name)
    shown = default if default is not None else f"{field_default(cls, name)}"
    return f"{doc} (default {shown})".replace("%", "%%")


def add_config_option(
    parser: argparse.ArgumentParser, flag: str, cls: type, name: str, default_text: str | None = None, **kwargs: Any
) -> argparse.Action:
    """Add ``flag`` for field ``name`` of config dataclass ``cls``: help from the field's docstring.

    Without ``default_text`` the option's default is the dataclass's; with it, the option defaults to
    None (the caller fills it in, from a preset, say) and ``default_text`` says what that means.
    """
    if default_text is None:
        kwargs.setdefault("default", field_default(cls, name))
    return parser.add_argument(flag, help=field_help(cls, name, default_text), **kwargs)


def add_scale_option(parser: argparse.ArgumentParser, scales: Mapping[str, object], help: str) -> None:
    """Add ``--scale`` among the study's named ``scales`` (default quick); the old name ``cpu`` is deprecated."""
    parser.add_argument(
        "--scale",
        type=renamed_choice(tuple(scales), {"cpu": "quick"}, "--scale"),
        choices=tuple(scales),
        default="quick",
        help=f"{help}; cpu is the deprecated name of quick",
    )


def add_json_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--json PATH``."""
    parser.add_argument(
        "--json", metavar="PATH", help="also write the numbers (measurements and settings) as JSON to PATH"
    )


def add_device_option(parser: argparse.ArgumentParser, what: str = "where the networks run") -> None:
    """Add ``--device`` (default auto); :func:`genie_inr.cli.main.main` resolves it before the command runs."""
    parser.add_argument(
        "--device",
        default="auto",
        help=f"torch device, {what}: auto (cuda if available, else cpu), cpu, cuda, cuda:N or mps "
        "(default %(default)s)",
    )


def add_head_option(parser: argparse.ArgumentParser, what: str = "head to read") -> None:
    """Add ``--head H`` (default 0)."""
    parser.add_argument("--head", type=int, default=0, metavar="H", help=f"{what} (default %(default)s)")


def add_seed_option(parser: argparse.ArgumentParser, what: str = "seed of every random draw") -> None:
    """Add ``--seed`` (default 0)."""
    parser.add_argument("--seed", type=int, default=0, help=f"{what.replace('%', '%%')} (default %(default)s)")


def add_memory_budget_option(parser: argparse.ArgumentParser, what: str = "") -> None:
    """Add ``--memory-budget GIB``; read it with :func:`memory_budget_bytes`."""
    parser.add_argument(
        "--memory-budget",
        type=float,
        default=DEFAULT_MEMORY_BUDGET / 1024**3,
        metavar="GIB",
        help=f"most GiB of cached band features{what} (default %(default)g)",
    )


def memory_budget_bytes(args: argparse.Namespace) -> int:
    """Return ``--memory-budget`` in bytes after checking it is positive."""
    if not args.memory_budget > 0:
        raise GenieInputError(f"--memory-budget must be positive, got {args.memory_budget}")
    return int(args.memory_budget * 1024**3)


def add_out_folder_option(parser: argparse.ArgumentParser, default: str | None, required: bool = False) -> None:
    """Add ``--out DIR``, the output folder."""
    help = "output folder" + (" (default %(default)s)" if default is not None else "")
    parser.add_argument("--out", default=default, required=required, metavar="DIR", help=help)


#: ``--help`` of every MODEL argument.
MODEL_HELP = "genie-inr checkpoint (.safetensors), or a bundled model's name: bunny, double-torus"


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


def add_lift_options(parser: argparse.ArgumentParser) -> None:
    """Add --lift M and --lift-degree."""
    parser.add_argument(
        "--lift",
        type=int,
        metavar="M",
        help=f"lift the model onto M^3 B-splines first (as genie-inr lift; {min(DEGREES) + 1}.."
        f"{MAX_FUNCTIONS_PER_AXIS}) and edit the lifted model: local drags, a wider span (a lifted MODEL is edited "
        "lifted without this flag)",
    )
    parser.add_argument(
        "--lift-degree",
        type=int,
        choices=DEGREES,
        default=DEFAULT_DEGREE,
        help="B-spline degree of --lift (default %(default)s)",
    )
