"""External edits (paper Sec. 4.5): ear lift, ear pull, single-head comparison, the authors' model."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from genie_inr.cli.arguments import add_config_option, add_device_option, add_out_folder_option, add_seed_option
from genie_inr.cli.command_paths import declare_paths
from genie_inr.configs import StudyExternalConfig
from genie_inr.studies import EXTERNAL_SCALES

HELP = "external edits: bunny ear lift and ear pull, one-shot edits toward held-out shapes (Table 3)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_out_folder_option(p, StudyExternalConfig)
    add_config_option(p, "--scale", StudyExternalConfig, "scale", choices=tuple(EXTERNAL_SCALES))
    add_config_option(p, "--authors-model", StudyExternalConfig, "authors_model", metavar="FILE")
    add_seed_option(p, StudyExternalConfig)
    add_device_option(p, StudyExternalConfig)
    declare_paths(p, inputs=("authors_model",), folders=("out",))


def run(args: argparse.Namespace) -> None:
    from genie_inr.io import check_output_folder, staged_output_folder, write_json
    from genie_inr.studies import run_external_study, run_record, write_external_report

    out = check_output_folder(args.out)
    authors = Path(args.authors_model)
    present = authors.exists()  # a FIFO or a folder is there, and refused by the loader (before any fit), not skipped
    if not present:
        print(f"note: authors' model not found at {authors}; skipping that part", file=sys.stderr)
    with staged_output_folder(out) as folder:  # moved onto --out when every file is written
        result = run_external_study(
            folder.path,
            EXTERNAL_SCALES[args.scale],
            authors_model=str(authors) if present else None,
            seed=args.seed,
            device=args.device,
        )
        record = run_record(args.argv, args.device)
        write_json(folder.path / "results.json", {**record.to_dict(), **result.to_dict()})
        report = folder.final(write_external_report(folder.path / "report.md", result, record.command))
    for r in result.rows:
        print(
            f"{r.row:22s} {r.model:11s} CD {r.chamfer:.2e} HD {r.hausdorff:.2e} (head 0: CD {r.chamfer_unedited:.2e})"
        )
    print(f"wrote {report}, results.json and {len(result.figures)} figures in {out} ({result.seconds:.0f} s)")
