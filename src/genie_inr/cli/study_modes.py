"""``genie-inr study modes``: the mode gallery (paper Fig. 3)."""

from __future__ import annotations

import argparse

from genie_inr.checkpoint import model_caption, model_path
from genie_inr.cli.arguments import (
    add_device_option,
    add_head_option,
    add_out_folder_option,
    add_seed_option,
    load_checkpoint_head,
    parse_mode_indices,
    resolution,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.memory_estimate import require_study_memory
from genie_inr.cli.process_group import mark_distributed, study_output_folder
from genie_inr.sampling import DEFAULT_GRAM_SAMPLES
from genie_inr.studies import DEFAULT_GALLERY_AMPLITUDE

HELP = "mode gallery: the shape deformed along chosen Gram modes (Fig. 3)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    mark_distributed(p)
    p.add_argument("model", metavar="MODEL", help="checkpoint, or a bundled model name (bunny, double-torus)")
    p.add_argument(
        "--modes", default="0,10,39", metavar="I,J,...", help="comma-separated mode indices (default %(default)s)"
    )
    p.add_argument(
        "--amplitude",
        type=float,
        default=DEFAULT_GALLERY_AMPLITUDE,
        help="rms normal displacement of the surface, SDF units (default %(default)s)",
    )
    add_out_folder_option(p, "study-modes")
    add_head_option(p, "head to deform")
    p.add_argument(
        "--n",
        type=int,
        default=DEFAULT_GRAM_SAMPLES,
        help="volumetric sample points N of the Gram (default %(default)s)",
    )
    p.add_argument("--resolution", type=resolution, default=128, help="grid resolution (default %(default)s)")
    p.add_argument("--up", choices=("x", "y", "z"), default="y", help="axis drawn pointing up (default %(default)s)")
    add_seed_option(p, "seed of the Gram and surface samples")
    add_device_option(p)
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
