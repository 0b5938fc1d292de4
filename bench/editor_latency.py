"""Benchmark: the editor's latency from a parameter change to the new mesh, as a user moves the controls.

    python bench/editor_latency.py in-process [--resolutions 128 256] [--moves 30] [--baseline]
        [--marching-cubes lewiner flying-edges] [--two-head-resolutions 128]
    python bench/editor_latency.py browser [--resolution 128] [--moves 20] [--idle-seconds 5] [--out FILE.json]
        [--variants default scale-0.5 no-vsync] [--rounds 2]
    python bench/editor_latency.py drag-events [--resolution 128] [--moves 20] [--threads 2] [--ab-rounds 2]
        [--out FILE.json]

Each command is a module of its own beside this one, with the details in its docstring (and its ``--help``):

- ``in-process`` (``editor_latency_in_process.py``): a :class:`~genie_inr.view.ShapeEditor` in this process,
  start-up, random slider moves and a blend sweep, with and without the reachable band;
- ``browser`` (``editor_latency_browser.py``, with ``editor_latency_page_timeline.py`` reading the page's
  stages): end to end in headless Chromium, from the page's input event to the mesh frame's arrival and draw;
- ``drag-events`` (``editor_latency_drag_events.py``): warm handle-drag events beside slider moves, in process.

``editor_latency_timing.py`` holds the timing summaries they share.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import editor_latency_browser
import editor_latency_drag_events
import editor_latency_in_process
import torch


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser(
        "in-process",
        help="ShapeEditor in this process: start-up, slider moves, blend sweep",
        description=editor_latency_in_process.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--resolutions", type=int, nargs="+", default=[128, 256])
    p.add_argument("--moves", type=int, default=30, help="random slider moves per run")
    p.add_argument("--baseline", action="store_true", help="also run the editor without the reachable band")
    p.add_argument(
        "--marching-cubes",
        nargs="+",
        default=["flying-edges"],
        choices=["lewiner", "flying-edges"],
        help="marching-cubes methods, each replaying the same moves on the same editor",
    )
    p.add_argument("--two-head-resolutions", type=int, nargs="+", default=None, help="grids of the blend sweep")
    p.add_argument("--threads", type=int, default=2, help="torch threads")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=Path("bench-editor-latency.json"))
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    b = sub.add_parser(
        "browser",
        help="end to end in headless Chromium: input event to mesh frame arrival",
        description=editor_latency_browser.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    b.add_argument("--resolution", type=int, default=128)
    b.add_argument("--moves", type=int, default=20)
    b.add_argument("--idle-seconds", type=float, default=5.0)
    b.add_argument("--out", type=Path, default=None)
    b.add_argument(
        "--variants", nargs="+", default=["default"], choices=sorted(editor_latency_browser.BROWSER_VARIANTS)
    )
    b.add_argument("--rounds", type=int, default=1, help="times each variant runs, alternating")
    d = sub.add_parser(
        "drag-events",
        help="in-process: warm handle-drag events beside slider moves",
        description=editor_latency_drag_events.drag_events.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    d.add_argument("--resolution", type=int, default=128)
    d.add_argument("--moves", type=int, default=20)
    d.add_argument("--out", type=Path, default=None)
    d.add_argument("--threads", type=int, default=2, help="torch threads (the band mat-vec and flying edges follow)")
    d.add_argument(
        "--ab-rounds", type=int, default=2, help="rounds of the drag with certified upper neighbours on and off"
    )
    args = parser.parse_args()
    if args.command == "drag-events":
        torch.set_num_threads(args.threads)
    if args.command in ("browser", "drag-events"):
        result = (
            editor_latency_browser.browser(
                args.resolution, args.moves, args.idle_seconds, variants=tuple(args.variants), rounds=args.rounds
            )
            if args.command == "browser"
            else editor_latency_drag_events.drag_events(args.resolution, args.moves, ab_rounds=args.ab_rounds)
        )
        text = json.dumps(result, indent=2)
        print(text)
        if args.out is not None:
            args.out.write_text(text + "\n")
        return
    torch.set_num_threads(args.threads)
    record = editor_latency_in_process.in_process(
        args.resolutions,
        args.moves,
        args.baseline,
        args.seed,
        progress=not args.no_progress,
        methods=tuple(args.marching_cubes),
        two_head_resolutions=args.two_head_resolutions,
    )
    args.out.write_text(json.dumps(record, indent=2, default=float))
    print(f"\nwrote {args.out}")


if __name__ == "__main__":
    main()
