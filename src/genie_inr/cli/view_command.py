"""``genie-inr view``: the interactive editor in the browser."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from genie_inr.cli.arguments import (
    add_config_option,
    add_device_option,
    add_lift_options,
    add_memory_budget_option,
    add_model_argument,
    load_checkpoint_head,
    memory_budget_bytes,
    resolution,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.command_table import COMMAND_HELP
from genie_inr.cli.memory_estimate import require_memory
from genie_inr.cli.termination import stop_signal_waiter
from genie_inr.configs import ViewConfig
from genie_inr.errors import GenieInputError
from genie_inr.mesh import MARCHING_CUBES_METHODS
from genie_inr.mesh.grid_memory import grid_bytes


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "view",
        help=COMMAND_HELP["view"],
        description="Start a local web editor (viser): mode sliders, head blends, target-mesh edits with eta, "
        "undo/reset, save and export. It listens on 127.0.0.1 unless --host says otherwise, and opens only at the "
        "printed URL, which holds a secret token; connections without it, or from another web site, are refused. "
        "Save, export and target paths must lie inside --root, and existing files are replaced only when asked.",
    )
    add_model_argument(p, ViewConfig)
    add_config_option(p, "--port", ViewConfig, "port", type=int)
    add_config_option(p, "--host", ViewConfig, "host")
    add_config_option(p, "--resolution", ViewConfig, "resolution", type=resolution)
    add_config_option(p, "--num-modes", ViewConfig, "num_modes", type=int, metavar="K")
    add_config_option(p, "--marching-cubes", ViewConfig, "marching_cubes", choices=MARCHING_CUBES_METHODS)
    add_config_option(p, "--root", ViewConfig, "root", metavar="DIR")
    add_lift_options(p, ViewConfig)
    add_memory_budget_option(p, ViewConfig)
    add_device_option(p, ViewConfig)
    declare_paths(p, inputs=("model",), checkpoints=("model",))
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from genie_inr.view import EditorServer, ShapeEditor

    if not 0 <= args.port <= 65535:
        raise GenieInputError(f"--port must be in 0..65535, got {args.port}")
    check_editor_root(args.root)  # before the band is built (minutes at high resolution), not after
    memory_budget = memory_budget_bytes(args)
    require_memory(grid_bytes(args.resolution), f"--resolution {args.resolution}")
    ckpt = load_checkpoint_head(args.model, 0, args.device)
    t0 = time.perf_counter()
    editor = ShapeEditor(
        ckpt,
        args.resolution,
        args.num_modes,
        memory_budget=memory_budget,
        progress=True,
        marching_cubes=args.marching_cubes,
        lift=args.lift,
        lift_degree=args.lift_degree,
    )
    print(editor.band.note, flush=True)
    try:
        server = EditorServer(editor, args.host, args.port, root=args.root, protected=(args.model,))
    except OSError as exc:
        raise GenieInputError(f"cannot listen on {args.host}:{args.port}: {exc}") from exc
    if args.host not in ("127.0.0.1", "localhost", "::1"):
        print(f"genie-inr: warning: listening on {args.host}: anyone who can reach it can drive the editor")
    wait_for_stop_signal = stop_signal_waiter()
    print(f"editor ready in {time.perf_counter() - t0:.1f} s: {server.url}  (Ctrl-C to stop)", flush=True)
    received = wait_for_stop_signal()
    server.stop()
    print(f"editor stopped ({received})", flush=True)


def check_editor_root(root: str) -> Path:
    """Return ``--root`` as a Path after checking that it is an existing folder (what the editor's folder needs)."""
    folder = Path(root)
    try:
        is_folder, exists = folder.is_dir(), folder.exists()
    except OSError as exc:  # a name too long, a loop of links
        raise GenieInputError(f"--root {root[:120]}: {exc.strerror or exc}") from None
    if not is_folder:
        raise GenieInputError(f"--root {root[:120]} {'is not a folder' if exists else 'does not exist'}")
    return folder
