"""``genie-inr study stability``: Gram stability under sampling (paper section 4.1, Fig. 4)."""

from __future__ import annotations

import argparse

from genie_inr.checkpoint import model_path
from genie_inr.cli.arguments import (
    add_config_option,
    add_device_option,
    add_head_option,
    add_model_argument,
    add_out_folder_option,
    add_scale_option,
    add_seed_option,
    load_checkpoint_head,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.process_group import mark_distributed, study_output_folder
from genie_inr.configs import StudyStabilityConfig
from genie_inr.studies import STABILITY_SCALES

HELP = "Gram stability under sampling: band sweep and N sweep (Fig. 4)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    mark_distributed(p)
    add_model_argument(p, StudyStabilityConfig)
    add_out_folder_option(p, StudyStabilityConfig)
    add_scale_option(p, StudyStabilityConfig, STABILITY_SCALES)
    add_head_option(p, StudyStabilityConfig)
    base = "recorded, else the zero level set"
    add_config_option(p, "--base", StudyStabilityConfig, "base", base, metavar="MESH")
    add_config_option(p, "--bias", StudyStabilityConfig, "bias", action=argparse.BooleanOptionalAction)
    add_seed_option(p, StudyStabilityConfig)
    add_device_option(p, StudyStabilityConfig)
    declare_paths(p, inputs=("model", "base"), folders=("out",), checkpoints=("model",))


def run(args: argparse.Namespace) -> None:
    from genie_inr.checkpoint import checkpoint_base_shape
    from genie_inr.studies import (
        plot_band_sweep,
        plot_n_sweep,
        run_record,
        run_stability_study,
        stability_markdown,
        write_report,
    )

    path = model_path(args.model)
    ckpt = load_checkpoint_head(str(path), args.head, args.device)
    scale = STABILITY_SCALES[args.scale]
    base = checkpoint_base_shape(ckpt, args.head, args.base)
    # Rank 0's folder, staged and moved onto --out at the end, or a throwaway one on the other ranks.
    with study_output_folder(args.out) as folder:
        out = folder.path
        results = run_stability_study(ckpt, args.head, base, scale, args.bias, args.seed, progress=False)
        plot_band_sweep(results, out / "fig4a_band_sweep.png")
        plot_n_sweep(results, out / "fig4b_n_sweep.png")
        report, data = write_report(
            out,
            stability_markdown(results, scale, path.name, args.bias),
            {
                "model": str(path),
                "scale": args.scale,
                "bias": args.bias,
                "seed": args.seed,
                "run": run_record(args.argv, args.device).to_dict(),
                **results.to_dict(),
            },
        )
        top = max(scale.draw_sizes)
        print(f"band sweep (top-{scale.k} similarity; agreement with volumetric / reproducibility at N = {top:,}):")
        for s in results.settings:
            print(
                f"  {s:>14}: {results.agreement[s]['similarity']:.3f} / "
                f"{results.reproducibility[s][top]['similarity']:.3f}"
            )
        print(f"recommended: volumetric, N = {results.recommended_n}")
    print(f"wrote {folder.final(report)}, {folder.final(data)} and figures in {folder.target}")
