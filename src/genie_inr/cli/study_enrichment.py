"""``genie-inr study enrichment``: span enrichment by multi-head training (paper sections 4.3-4.4, Table 2)."""

from __future__ import annotations

import argparse
import time
from dataclasses import asdict

from genie_inr.cli.arguments import (
    add_config_option,
    add_device_option,
    add_out_folder_option,
    add_scale_option,
    add_seed_option,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.configs import StudyEnrichmentConfig
from genie_inr.errors import GenieInputError
from genie_inr.studies import ENRICHMENT_SCALES

HELP = "span enrichment: single-head vs multi-head one-shot edits on five shapes (Table 2)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_config_option(p, "--shapes", StudyEnrichmentConfig, "shapes")
    add_scale_option(p, StudyEnrichmentConfig, ENRICHMENT_SCALES)
    add_seed_option(p, StudyEnrichmentConfig)
    add_out_folder_option(p, StudyEnrichmentConfig)
    add_device_option(p, StudyEnrichmentConfig)
    declare_paths(p, inputs=(), folders=("out",))


def run(args: argparse.Namespace) -> None:
    from genie_inr.families import FAMILIES
    from genie_inr.io import staged_output_folder
    from genie_inr.studies import (
        enrichment_markdown,
        enrichment_settings,
        enrichment_verdict,
        run_enrichment_shape,
        run_record,
        write_report,
    )

    shapes = [s.strip() for s in args.shapes.split(",") if s.strip()]
    unknown = [s for s in shapes if s not in FAMILIES]
    if unknown or not shapes:
        raise GenieInputError(f"unknown shape(s) {', '.join(unknown) or '(none)'}: use {', '.join(FAMILIES)}")
    scale = ENRICHMENT_SCALES[args.scale]
    settings = enrichment_settings(args.scale, scale, args.seed)
    record = run_record(args.argv, args.device).to_dict()
    results = []
    with staged_output_folder(args.out) as folder:
        out = folder.path
        for shape in shapes:
            t0 = time.perf_counter()
            r = run_enrichment_shape(shape, scale, out, args.seed, device=args.device)
            results.append(r)
            print(
                f"{shape}: multi-head {'better' if enrichment_verdict(r) else 'NOT better'} "
                f"({time.perf_counter() - t0:.0f} s)",
                flush=True,
            )
            # Rewritten and published after every shape, so a stopped run keeps the shapes it finished (and
            # only those: the figures of a shape cut short stay in the staged folder, which is removed).
            done = len(results)
            partial = "" if done == len(shapes) else f" **Partial**: {done} of {len(shapes)} shapes so far."
            report, data = write_report(
                out,
                enrichment_markdown(results, settings + partial),
                {
                    "scale": args.scale,
                    "seed": args.seed,
                    "run": record,
                    "shapes": [asdict(r) for r in results],
                    "planned": shapes,
                },
            )
            folder.publish()
    print(f"wrote {folder.final(report)}, {folder.final(data)} and figures in {folder.target}")
