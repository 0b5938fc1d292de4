"""``genie-inr study modes``: the mode gallery (paper Fig. 3)."""

from __future__ import annotations

import argparse

from genie_inr.checkpoint import model_caption, model_path
from genie_inr.cli.arguments import (
    add_config_option,
    add_device_option,
    add_head_option,
    add_model_argument,
    add_out_folder_option,
    add_seed_option,
    add_up_option,
    load_checkpoint_head,
    parse_mode_indices,
    resolution,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.memory_estimate import require_study_memory
from genie_inr.cli.process_group import mark_distributed, study_output_folder
from genie_inr.configs import StudyModesConfig

HELP = "mode gallery: the shape deformed along chosen Gram modes (Fig. 3)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    mark_distributed(p)
    add_model_argument(p, StudyModesConfig)
    add_config_option(p, "--modes", StudyModesConfig, "modes", metavar="I,J,...")
    add_config_option(p, "--amplitude", StudyModesConfig, "amplitude", type=float)
    add_out_folder_option(p, StudyModesConfig)
    add_head_option(p, StudyModesConfig)
    add_config_option(p, "--n", StudyModesConfig, "n", type=int)
    add_config_option(p, "--resolution", StudyModesConfig, "resolution", type=resolution)
    add_up_option(p, StudyModesConfig)
    add_seed_option(p, StudyModesConfig)
    add_device_option(p, StudyModesConfig)
    declare_paths(p, inputs=("model",), folders=("out",), checkpoints=("model",))


def run(args: argparse.Namespace) -> None:
    from genie_inr.studies import run_mode_gallery, run_record, write_gallery_report

    path = model_path(args.model)
    ckpt = load_checkpoint_head(str(path), args.head, args.device)
    require_study_memory(ckpt.model, args.n, args.resolution)
    modes = parse_mode_indices(args.modes)
    # Rank 0's folder, staged and moved onto --out at the end, or a throwaway one on the other ranks.
    with study_output_folder(args.out) as folder:
        out = folder.path
        entries, picture = run_mode_gallery(
            ckpt,
            modes,
            out,
            amplitude=args.amplitude,
            head=args.head,
            n=args.n,
            resolution=args.resolution,
            seed=args.seed,
            caption=model_caption(path),
            up=args.up,
        )
        report, data = write_gallery_report(
            out, path, args.n, args.resolution, entries, picture, run_record(args.argv, args.device)
        )
    for e in entries:
        print(f"mode {e.mode}: eigenvalue {e.eigenvalue:.4g}, rms displacement {e.amplitude:g}, alpha {e.alpha:.4g}")
    print(f"wrote {folder.final(picture)}, {folder.final(report)}, {folder.final(data)}")
