"""The ``genie-inr`` command: subcommands, and bad input turned into one-line errors."""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import sys
from collections.abc import Sequence

from genie_inr.cli.arguments import add_config_option, resolve_device
from genie_inr.cli.command_paths import checked_command_paths, guarded_run
from genie_inr.cli.command_table import COMMANDS
from genie_inr.cli.messages import OneLineErrorParser, one_line
from genie_inr.cli.process_group import join_process_group
from genie_inr.cli.standard_output import StandardOutputError, guarded_stdout, silence_stdout
from genie_inr.cli.termination import terminate_as_interrupt
from genie_inr.cli.validation import apply_option_ranges
from genie_inr.configs import GlobalOptions
from genie_inr.devices import always_available
from genie_inr.distributed.peer_lost import PeerLostError
from genie_inr.errors import GenieInputError, ResultCheckError
from genie_inr.threads import THREADS_VARIABLE, parse_thread_count, thread_policy


def build_parser(command: str | None = "") -> argparse.ArgumentParser:
    """Return the argument parser with every subcommand.

    ``command``: "" builds every subcommand's parser; a command's name builds that one's alone, and None none,
    each other command being listed with its one-line help only (what ``genie-inr --help`` shows). The CLI
    builds only the command it is asked for (:func:`command_word`), so it imports that command's module alone.
    """
    from genie_inr.version import __version__

    parser = OneLineErrorParser(
        prog="genie-inr",
        description="Fit, mesh, measure, render and edit neural signed distance fields, and run studies.",
    )
    parser.add_argument("--version", action="version", version=f"genie-inr {__version__}")
    add_config_option(parser, ("-v", "--verbose"), GlobalOptions, "verbose", action="store_true")
    _add_threads_option(parser, default=None)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, (module, summary) in COMMANDS.items():
        if command == "" or command == name:
            importlib.import_module(module).add_parser(sub)
        else:
            sub.add_parser(name, help=summary)
    for leaf in _leaf_parsers(sub):
        _add_threads_option(leaf, default=argparse.SUPPRESS)
    apply_option_ranges(parser)
    return parser


def command_word(argv: Sequence[str]) -> str | None:
    """Return the subcommand named in ``argv`` (the first word that is one, past the top-level options), or None."""
    words = iter(argv)
    for word in words:
        if word == "--threads":
            next(words, None)  # its value
        elif word in COMMANDS:
            return word
        elif not word.startswith("-"):
            return None
    return None


def _add_threads_option(parser: argparse.ArgumentParser, default: object) -> None:
    """Add ``--threads N``; on subcommands its default is SUPPRESS so it never hides the top-level value."""
    add_config_option(
        parser,
        "--threads",
        GlobalOptions,
        "threads",
        f"${THREADS_VARIABLE}, else $OMP_NUM_THREADS, else the cores that other jobs leave free, measured at start; "
        "see docs/benchmarks.md",
        type=_thread_count,
        default=default,
        metavar="N",
    )


def _thread_count(text: str) -> int:
    """argparse type: a whole number of threads in 1..:func:`~genie_inr.threads.max_thread_count`."""
    if not text.strip().isdigit() or int(text) < 1:
        shown = text if len(text) <= 40 else text[:37] + "..."
        raise argparse.ArgumentTypeError(f"threads must be a whole number of at least 1, got '{shown}'")
    try:
        return parse_thread_count(text.strip(), "threads")
    except GenieInputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _leaf_parsers(sub: argparse._SubParsersAction) -> list[argparse.ArgumentParser]:
    """Return every parser under ``sub`` that has no subcommands of its own (``study NAME`` included)."""
    leaves = []
    for parser in dict.fromkeys(sub.choices.values()):  # aliases map to the same parser
        nested = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        leaves += [leaf for action in nested for leaf in _leaf_parsers(action)] if nested else [parser]
    return leaves


def _configure_logging(verbose: bool) -> None:
    """Send the library's log records to stderr as ``genie-inr: warning: ...`` lines."""
    logger = logging.getLogger("genie_inr")
    for handler in list(logger.handlers):
        if getattr(handler, "genie_inr_cli", False):
            logger.removeHandler(handler)
    handler = logging.StreamHandler(sys.stderr)
    handler.genie_inr_cli = True  # type: ignore[attr-defined]
    handler.setFormatter(logging.Formatter("genie-inr: %(levelname)s: %(message)s"))
    logger.addHandler(handler)
    logger.setLevel(logging.INFO if verbose else logging.WARNING)


def shutdown() -> None:
    """Leave the ``torchrun`` process group, if one was joined (none can be without genie_inr.distributed)."""
    process_group = sys.modules.get("genie_inr.distributed.process_group")
    if process_group is not None:
        process_group.shutdown()


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; return the exit code (0 success, 2 bad input, 3 a result that failed its check, 1 a bug).

    Before the command runs, its outputs are checked against its inputs and each other (see
    :mod:`genie_inr.cli.command_paths`); SIGTERM is handled like Ctrl-C. Error messages are one line,
    cut to a bounded length. Set ``GENIE_INR_DEBUG=1`` to see the full traceback of an unexpected failure.
    """
    words = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(command_word(words))
    try:
        args = parser.parse_args(words)
    except SystemExit as exc:  # a usage error (2, one line printed) or --help/--version (0)
        return exc.code if isinstance(exc.code, int) else 2
    args.argv = words  # for the run records of the reports
    _configure_logging(args.verbose)
    try:
        with guarded_stdout(), terminate_as_interrupt():
            # Every --device is checked before any work or output; one that may be missing (cuda, mps) before the
            # paths too. auto and cpu never fail: they wait until the paths are checked, so that a bad path is
            # refused without importing torch.
            device = getattr(args, "device", None)
            if device is not None and not always_available(device):
                args.device = resolve_device(device)
            # Paths are checked on every rank before the rendezvous, so a bad path fails all ranks alike.
            checked_command_paths(args)
            if device is not None:
                args.device = resolve_device(args.device)
            join_process_group(args)
            import numpy as np

            work_points = getattr(args, "work_points", None)
            # Floating-point overflow is reported by the finiteness checks at every output, not as numpy warnings.
            with (
                np.errstate(over="ignore", invalid="ignore", divide="ignore"),
                thread_policy(args.threads, work_points(args) if work_points is not None else None),
            ):
                guarded_run(args, args.run)
            sys.stdout.flush()  # a full or closed standard output fails here, reported below, not at exit
    except StandardOutputError as exc:  # the results could not be printed (>/dev/full, a closed pipe)
        silence_stdout()
        print(f"genie-inr: error: {one_line(str(exc))}", file=sys.stderr)
        return 2
    except GenieInputError as exc:
        print(f"genie-inr: error: {one_line(str(exc))}", file=sys.stderr)
        return 2
    except ResultCheckError as exc:
        print(f"genie-inr: error: {one_line(str(exc))}", file=sys.stderr)
        return 3
    except PeerLostError as exc:
        print(f"genie-inr: error: {exc}; no output was written", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("genie-inr: interrupted; no output was written for the unfinished step", file=sys.stderr)
        return 130
    except MemoryError:
        print("genie-inr: error: out of memory: ask for fewer samples or a coarser grid", file=sys.stderr)
        return 2
    except Exception as exc:
        if os.environ.get("GENIE_INR_DEBUG"):
            raise
        print(
            one_line(f"genie-inr: failed: {type(exc).__name__}: {exc}") + " (set GENIE_INR_DEBUG=1 for a traceback)",
            file=sys.stderr,
        )
        return 1
    finally:
        shutdown()
        try:  # lines printed before another error: if they cannot be written either, drop them quietly
            sys.stdout.flush()
        except (OSError, ValueError):
            silence_stdout()
    return 0


if __name__ == "__main__":
    sys.exit(main())
