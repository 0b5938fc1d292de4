"""``genie-inr study in-span``: one-shot edits toward in-span targets (paper section 4.2, Fig. 5, Table 3)."""

from __future__ import annotations

import argparse

from genie_inr.checkpoint import model_caption, model_path
from genie_inr.cli.arguments import (
    add_config_argument,
    add_config_option,
    add_device_option,
    add_out_folder_option,
    add_seed_option,
    load_checkpoint_head,
    resolution,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.memory_estimate import require_study_memory
from genie_inr.cli.process_group import mark_distributed, study_output_folder
from genie_inr.configs import StudyInSpanConfig

HELP = "in-span one-shot edits and their CD/HD (Fig. 5, Table 3 in-span rows)"

#: The arguments recorded as the study's settings.
SETTINGS = ("models", "edits", "modes_per_edit", "max_mode", "amplitude", "n", "resolution", "seed")


def add_arguments(p: argparse.ArgumentParser) -> None:
    mark_distributed(p)
    add_config_argument(p, StudyInSpanConfig, "models", nargs="*", metavar="MODEL")
    add_config_option(p, "--edits", StudyInSpanConfig, "edits", type=int)
    add_config_option(p, "--modes-per-edit", StudyInSpanConfig, "modes_per_edit", type=int)
    add_config_option(p, "--max-mode", StudyInSpanConfig, "max_mode", type=int)
    add_config_option(p, "--amplitude", StudyInSpanConfig, "amplitude", type=float)
    add_config_option(p, "--n", StudyInSpanConfig, "n", type=int)
    add_config_option(p, "--resolution", StudyInSpanConfig, "resolution", type=resolution)
    add_seed_option(p, StudyInSpanConfig)
    add_out_folder_option(p, StudyInSpanConfig)
    add_device_option(p, StudyInSpanConfig)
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
