"""``genie-inr study in-span``: one-shot edits toward in-span targets (paper section 4.2, Fig. 5, Table 3)."""

from __future__ import annotations

import argparse

from genie_inr.checkpoint import model_caption, model_path
from genie_inr.cli.arguments import (
    add_device_option,
    add_out_folder_option,
    add_seed_option,
    load_checkpoint_head,
    resolution,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.memory_estimate import require_study_memory
from genie_inr.cli.process_group import mark_distributed, study_output_folder
from genie_inr.sampling import DEFAULT_GRAM_SAMPLES

HELP = "in-span one-shot edits and their CD/HD (Fig. 5, Table 3 in-span rows)"

#: The arguments recorded as the study's settings.
SETTINGS = ("models", "edits", "modes_per_edit", "max_mode", "amplitude", "n", "resolution", "seed")


def add_arguments(p: argparse.ArgumentParser) -> None:
    mark_distributed(p)
    p.add_argument(
        "models",
        nargs="*",
        metavar="MODEL",
        default=["bunny", "double-torus"],
        help="checkpoints or bundled model names (default: the bundled bunny and double-torus)",
    )
    p.add_argument("--edits", type=int, default=3, help="edits per model (default %(default)s)")
    p.add_argument("--modes-per-edit", type=int, default=3, help="modes combined in each target (default %(default)s)")
    p.add_argument(
        "--max-mode", type=int, default=20, help="modes are drawn among the top MAX_MODE (default %(default)s)"
    )
    p.add_argument("--amplitude", type=float, default=0.01, help="mode amplitude, SDF units (default %(default)s)")
    p.add_argument(
        "--n", type=int, default=DEFAULT_GRAM_SAMPLES, help="volumetric sample points N (default %(default)s)"
    )
    p.add_argument("--resolution", type=resolution, default=128, help="grid resolution (default %(default)s)")
    add_seed_option(p, "seed of the targets and samples")
    add_out_folder_option(p, "study-in-span")
    add_device_option(p)
    declare_paths(p, inputs=("models",), folders=("out",), checkpoints=("models",))


def run(args: argparse.Namespace) -> None:
    from genie_inr.studies import PAPER_TABLE3, run_in_span_study, run_record, write_in_span_report

    require_study_memory(None, args.n, args.resolution)
    # Every model is read and checked before any work, so a bad second model is refused with nothing written.
    loaded = [(name, model_path(name)) for name in args.models]
    checkpoints = [load_checkpoint_head(str(path), 0, args.device) for _, path in loaded]
    # Rank 0's folder, staged and moved onto --out at the end, or a throwaway one on the other ranks.
    with study_output_folder(args.out) as folder:
        out = folder.path
        models = []
        for (name, path), ckpt in zip(loaded, checkpoints, strict=True):
            label = name if name in PAPER_TABLE3 else path.stem
            edits, picture = run_in_span_study(
                ckpt,
                out,
                edits=args.edits,
                modes_per_edit=args.modes_per_edit,
                max_mode=args.max_mode,
                amplitude=args.amplitude,
                n=args.n,
                resolution=args.resolution,
                seed=args.seed,
                caption=model_caption(path),
                name=label,
            )
            models.append((label, edits, picture))
            for i, e in enumerate(edits):
                print(
                    f"{label} edit {i + 1}: eta {e.diagnostics.eta:.10f}, CD {e.distances.chamfer:.3e}, "
                    f"HD {e.distances.hausdorff:.3e}"
                )
        settings = {k: getattr(args, k) for k in SETTINGS}
        report, data = write_in_span_report(out, models, settings, run_record(args.argv, args.device))
    print(f"wrote {folder.final(report)}, {folder.final(data)} and figures in {folder.target}")
