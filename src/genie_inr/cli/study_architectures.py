"""``genie-inr study architectures``: SIREN, relu-pe and DeepSDF fitted and edited at a matched budget."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from genie_inr.cli.arguments import (
    add_config_option,
    add_device_option,
    add_out_folder_option,
    add_scale_option,
    add_seed_option,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.configs import StudyArchitecturesConfig
from genie_inr.errors import GenieInputError
from genie_inr.model import ARCHITECTURE_CONFIGS
from genie_inr.studies import ARCHITECTURE_SCALES

HELP = "fit and edit each architecture at a matched budget: which is most editable"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_config_option(p, "--shape", StudyArchitecturesConfig, "shape")
    add_out_folder_option(p, StudyArchitecturesConfig)
    add_scale_option(p, StudyArchitecturesConfig, ARCHITECTURE_SCALES)
    add_config_option(p, "--arch", StudyArchitecturesConfig, "arch", nargs="+", choices=list(ARCHITECTURE_CONFIGS))
    add_seed_option(p, StudyArchitecturesConfig)
    add_device_option(p, StudyArchitecturesConfig)
    add_config_option(p, "--progress", StudyArchitecturesConfig, "progress", action="store_true")
    declare_paths(p, inputs=("shape",), folders=("out",))


def run(args: argparse.Namespace) -> None:
    from genie_inr.io import staged_output_folder
    from genie_inr.studies import run_architecture_study, run_record, write_architecture_report

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise GenieInputError(f"--out exists and is not a folder: {out}")
    if not out.parent.is_dir():
        raise GenieInputError(f"folder of --out does not exist: {out.parent}")
    t0 = time.perf_counter()
    results, setup = run_architecture_study(args.shape, args.scale, args.arch, args.device, args.seed, args.progress)
    setup["seconds"] = time.perf_counter() - t0
    with staged_output_folder(out) as folder:  # the report, figure and JSON together, or none of them
        paths = {
            name: folder.final(path)
            for name, path in write_architecture_report(
                results, setup, folder.path, run_record(args.argv, args.device).command
            ).items()
        }
    for r in results:
        ins = [e for e in r.edits if e.in_span]
        outs = [e for e in r.edits if not e.in_span]
        print(
            f"{r.name:8s} {r.parameters:>7,} params  fit CD {r.fit_chamfer:.4f}  99% in "
            f"{r.spectrum['modes_for_99_percent']} modes  in-span eta "
            + "/".join(f"{e.eta:.4f}" for e in ins)
            + "  out-of-span eta "
            + "/".join(f"{e.eta:.3f}" for e in outs)
        )
    print(f"study took {setup['seconds']:.0f} s\nwrote {paths['report']}, {paths['figure']}, {paths['json']}")
