"""Constrained edits (issue 14): drags with keep regions and volume, brush edits, against GD-SDF (last) penalties."""

from __future__ import annotations

import argparse
import os
import shlex
import sys
from pathlib import Path

from genie_inr.checkpoint import load_checkpoint
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.study_compare import machine_description
from genie_inr.demo import bundled_bunny_checkpoint
from genie_inr.shapes import make_shape
from genie_inr.studies import (
    ConstrainedStudyConfig,
    constrained_report,
    ear_edit_models,
    prepare_output_folder,
    run_constrained_study,
    write_report,
)

HELP = "constrained edits: drag, keep region, volume, brush; GD-SDF (last) with the same constraints as penalties"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--out", default="genie-study-constrained", metavar="DIR", help="output folder (default %(default)s)"
    )
    p.add_argument(
        "--ear-models",
        metavar="DIR",
        help="folder with (or for) the span-enriched ear models of study compare; the ear-pull model's head 0 is "
        "studied too (fitting them takes about 15 minutes on 2 cores when they are not there)",
    )
    p.add_argument("--n", type=int, default=50_000, help="edit samples (default 50,000)")
    p.add_argument("--resolution", type=int, default=128, help="marching-cubes resolution (default 128)")
    p.add_argument("--seed", type=int, default=0, help="sampling seed (default 0)")
    declare_paths(p, folders=("out", "ear_models"))


def run(args: argparse.Namespace) -> None:
    out = prepare_output_folder(args.out)
    config = ConstrainedStudyConfig(samples=args.n, resolution=args.resolution, seed=args.seed)
    models = [("bundled bunny (1 head)", load_checkpoint(bundled_bunny_checkpoint()).model)]
    if args.ear_models:
        ear = ear_edit_models(make_shape("bunny-closed"), Path(args.ear_models), progress=False)
        pull = ear[1].checkpoint.model
        models.append((f"span-enriched ear-pull model ({pull.num_heads} heads)", pull))
    result = run_constrained_study(models, out, config)
    command = "genie-inr study constrained " + " ".join(shlex.quote(a) for a in sys.argv[3:])
    machine = machine_description(next(models[0][1].parameters()).device)
    machine += f", load average {os.getloadavg()[0]:.1f} at the end (the machine is shared)"
    report, _ = write_report(
        out, constrained_report(result, command, machine), {"command": command, "machine": machine, **result.to_dict()}
    )
    for r in result.rows:
        print(
            f"{r.model[:24]:24s} {r.case:22s} {r.method:28s} {r.seconds:8.4f} s  miss {r.handle_miss:.2e}  "
            f"far mean {r.far_mean_motion:.4f} max {r.far_max_motion:.4f}  dV/V {r.volume_change_relative:+.3%}"
        )
    print(f"wrote {report}, results.json and {', '.join(result.figures)} in {out} ({result.seconds:.0f} s)")
