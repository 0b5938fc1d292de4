"""External edits (paper Sec. 4.5): ear lift, ear pull, single-head comparison, the authors' model."""

from __future__ import annotations

import argparse
import shlex
import sys
from dataclasses import replace
from pathlib import Path

from genie_inr.cli.command_paths import declare_paths
from genie_inr.demo import bundled_bunny_checkpoint
from genie_inr.io import check_output_folder, write_json
from genie_inr.studies import ExternalStudyConfig, run_external_study, write_external_report

#: The authors' released model, relative to the repository root (not shipped with the package).
AUTHORS_MODEL = Path("../shared/models/bunny_ear_movement_two_head.json")

SCALES = {
    # 2 CPU cores: quick fits shortened to 1,500 steps; the single-head model is the bundled quick bunny fit.
    "quick": ExternalStudyConfig(preset="quick", fit_steps=1500, edit_samples=100_000, resolution=128),
    # A GPU: the paper's training preset (single head trained too), more samples, finer meshes.
    "paper": ExternalStudyConfig(preset="paper", edit_samples=500_000, resolution=256),
}


HELP = "external edits: bunny ear lift and ear pull, one-shot edits toward held-out shapes (Table 3)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="genie-study-external", metavar="DIR", help="output folder (default %(default)s)")
    p.add_argument("--scale", choices=tuple(SCALES), default="quick", help="quick (CPU, default) or paper (GPU)")
    p.add_argument(
        "--authors-model",
        default=str(AUTHORS_MODEL),
        metavar="FILE",
        help="the authors' two-head JSON model; skipped with a note if missing (default %(default)s)",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of fits, samples and metrics (default 0)")
    declare_paths(p, inputs=("authors_model",), folders=("out",))


def run(args: argparse.Namespace) -> None:
    out = check_output_folder(args.out)
    authors = Path(args.authors_model)
    if not authors.is_file():
        print(f"note: authors' model not found at {authors}; skipping that part", file=sys.stderr)
    config = replace(
        SCALES[args.scale],
        single_head_checkpoint=str(bundled_bunny_checkpoint()) if args.scale == "quick" else None,
        authors_model=str(authors) if authors.is_file() else None,
        seed=args.seed,
    )
    out.mkdir(exist_ok=True)
    result = run_external_study(out, config)
    command = "genie-inr study external " + " ".join(
        shlex.quote(a)
        for a in ("--out", str(out), "--scale", args.scale, "--authors-model", str(authors), "--seed", str(args.seed))
    )
    write_json(out / "results.json", {"command": command, **result.to_dict()})
    report = write_external_report(out / "report.md", result, command)
    for r in result.rows:
        print(
            f"{r.row:22s} {r.model:11s} CD {r.chamfer:.2e} HD {r.hausdorff:.2e} (head 0: CD {r.chamfer_unedited:.2e})"
        )
    print(f"wrote {report}, results.json and {len(result.figures)} figures in {out} ({result.seconds:.0f} s)")
