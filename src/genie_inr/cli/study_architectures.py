"""``genie-inr study architectures``: SIREN, relu-pe and DeepSDF fitted and edited at a matched budget."""

from __future__ import annotations

import argparse
import shlex
import sys
import time
from pathlib import Path

from genie_inr.cli.arguments import resolve_device
from genie_inr.cli.command_paths import declare_paths
from genie_inr.errors import GenieInputError
from genie_inr.model import ARCHITECTURES
from genie_inr.studies import ARCHITECTURE_SCALES, run_architecture_study, write_architecture_report

HELP = "fit and edit each architecture at a matched budget: which is most editable"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--shape", default="bunny", help="shape name or mesh file to fit (default: bunny)")
    p.add_argument("--out", default="study-architectures", metavar="DIR", help="output folder (default: %(default)s)")
    p.add_argument(
        "--scale",
        choices=list(ARCHITECTURE_SCALES),
        default="cpu",
        help="cpu: ~35k parameters, a few minutes on 2 cores (default); paper: the 8 x 128 budget, for a GPU; "
        "test: a tiny run, for smoke tests",
    )
    p.add_argument(
        "--arch", nargs="+", choices=list(ARCHITECTURES), default=list(ARCHITECTURES), help="architectures to compare"
    )
    p.add_argument("--seed", type=int, default=0, help="seed for points, initializations and batches (default 0)")
    p.add_argument("--device", default="auto", help="torch device for training: auto (cuda if available), cpu, cuda")
    p.add_argument("--progress", action="store_true", help="show training progress bars")
    declare_paths(p, inputs=("shape",), folders=("out",))


def run(args: argparse.Namespace) -> None:
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise GenieInputError(f"--out exists and is not a folder: {out}")
    if not out.parent.is_dir():
        raise GenieInputError(f"folder of --out does not exist: {out.parent}")
    device = resolve_device(args.device)
    t0 = time.perf_counter()
    results, setup = run_architecture_study(args.shape, args.scale, args.arch, device, args.seed, args.progress)
    setup["seconds"] = time.perf_counter() - t0
    command = "genie-inr " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:] else "genie-inr study"
    paths = write_architecture_report(results, setup, out, command)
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
