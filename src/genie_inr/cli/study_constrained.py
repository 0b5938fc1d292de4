"""Constrained edits: drags with keep regions and volume, brush edits, against GD-SDF (last) penalties."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from genie_inr.checkpoint import bundled_bunny_checkpoint
from genie_inr.cli.arguments import (
    add_config_option,
    add_device_option,
    add_out_folder_option,
    add_seed_option,
    resolution,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.memory_estimate import require_study_memory
from genie_inr.configs import StudyConstrainedConfig
from genie_inr.studies import ConstrainedStudyConfig

HELP = "constrained edits: drag, keep region, volume, brush; GD-SDF (last) with the same constraints as penalties"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_out_folder_option(p, StudyConstrainedConfig)
    add_config_option(p, "--ear-models", StudyConstrainedConfig, "ear_models", metavar="DIR")
    add_config_option(p, "--n", ConstrainedStudyConfig, "edit_samples", type=int)
    add_config_option(p, "--resolution", ConstrainedStudyConfig, "resolution", type=resolution)
    add_seed_option(p, StudyConstrainedConfig)
    add_device_option(p, StudyConstrainedConfig)
    declare_paths(p, folders=("out", "ear_models"))


def run(args: argparse.Namespace) -> None:
    from genie_inr.checkpoint import load_checkpoint
    from genie_inr.io import check_output_folder, staged_output_folder
    from genie_inr.shapes import make_shape
    from genie_inr.studies import constrained_report, ear_edit_models, run_constrained_study, run_record, write_report

    check_output_folder(args.out)  # before the ear models' fits
    require_study_memory(None, args.n, args.resolution)
    config = ConstrainedStudyConfig(edit_samples=args.n, resolution=args.resolution, seed=args.seed)
    models = [("bundled bunny (1 head)", load_checkpoint(bundled_bunny_checkpoint(), device=args.device).model)]
    if args.ear_models:
        ear = ear_edit_models(
            make_shape("bunny-closed"), Path(args.ear_models), progress=False, device=str(args.device)
        )
        pull = ear[1].checkpoint.model
        models.append((f"span-enriched ear-pull model ({pull.num_heads} heads)", pull))
    with staged_output_folder(args.out) as folder:  # moved onto --out when every file is written
        result = run_constrained_study(models, folder.path, config)
        run = run_record(args.argv, args.device)
        machine = f"{run.machine}, load average {os.getloadavg()[0]:.1f} at the end (the machine is shared)"
        report, _ = write_report(
            folder.path,
            constrained_report(result, run.command, machine),
            {**run.to_dict(), "machine": machine, **result.to_dict()},
        )
    for r in result.rows:
        print(
            f"{r.model[:24]:24s} {r.case:22s} {r.method:28s} {r.seconds:8.4f} s  miss {r.handle_miss:.2e}  "
            f"far mean {r.far_mean_motion:.4f} max {r.far_max_motion:.4f}  dV/V {r.volume_change_relative:+.3%}"
        )
    print(
        f"wrote {folder.final(report)}, results.json and {', '.join(result.figures)} in {folder.target} "
        f"({result.seconds:.0f} s)"
    )
