"""``genie-inr study modes``: the mode gallery (paper Fig. 3)."""

from __future__ import annotations

import argparse
from dataclasses import asdict

from genie_inr.cli.arguments import load_checkpoint_head, resolution
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.memory_estimate import require_study_memory
from genie_inr.demo import BUNNY_CAPTION, model_path
from genie_inr.studies import DEFAULT_AMPLITUDE, markdown_table, prepare_output_folder, run_mode_gallery, write_report
from genie_inr.studies.mode_gallery import __doc__ as GALLERY_DOC

HELP = "mode gallery: the shape deformed along chosen Gram modes (Fig. 3)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("model", metavar="MODEL", help="checkpoint, or a bundled model name (bunny, double-torus)")
    p.add_argument("--modes", default="0,10,39", help="comma-separated mode indices (default 0,10,39)")
    p.add_argument(
        "--amplitude",
        type=float,
        default=DEFAULT_AMPLITUDE,
        help=f"rms normal displacement of the surface, SDF units (default {DEFAULT_AMPLITUDE})",
    )
    p.add_argument("--out", default="study-modes", metavar="DIR", help="output folder (default study-modes)")
    p.add_argument("--head", type=int, default=0, help="head to deform (default 0)")
    p.add_argument("--n", type=int, default=100_000, help="volumetric samples of the Gram (default 100000)")
    p.add_argument("--resolution", type=resolution, default=128, help="grid resolution (default 128)")
    p.add_argument("--up", choices=("x", "y", "z"), default="y", help="axis drawn pointing up (default y)")
    declare_paths(p, inputs=("model",), folders=("out",))


def run(args: argparse.Namespace) -> None:
    path = model_path(args.model)
    ckpt = load_checkpoint_head(str(path), args.head)
    require_study_memory(ckpt.model, args.n, args.resolution)
    out = prepare_output_folder(args.out)
    try:
        modes = [int(k) for k in args.modes.split(",")]
    except ValueError:
        from genie_inr.errors import GenieInputError

        raise GenieInputError(f"--modes must be comma-separated integers, got '{args.modes}'") from None
    caption = BUNNY_CAPTION if "bunny" in path.name else None
    entries, picture = run_mode_gallery(
        ckpt, modes, out, args.amplitude, args.head, args.n, args.resolution, caption=caption, up=args.up
    )
    rows = [
        [e.mode, e.eigenvalue, e.requested_amplitude, e.amplitude, e.alpha, "yes" if e.clean else "no"] for e in entries
    ]
    md = "\n".join(
        [
            f"# Mode gallery: {path.name}",
            "",
            "Reproduces the paper's Fig. 3 with `genie-inr study modes`. Modes are eigenvectors of the Gram of the"
            f" penultimate features (with the bias column) over N = {args.n:,} volumetric samples, largest first.",
            "",
            "## How the amplitude is set",
            "",
            (GALLERY_DOC or "").split("\n\n", 1)[1].strip(),
            "",
            markdown_table(["mode", "eigenvalue", "requested rms", "used rms", "alpha (on v_k)", "clean"], rows),
            "",
            f"![mode gallery]({picture.name})",
        ]
    )
    report, data = write_report(
        out, md, {"model": str(path), "n": args.n, "resolution": args.resolution, "modes": [asdict(e) for e in entries]}
    )
    for e in entries:
        print(f"mode {e.mode}: eigenvalue {e.eigenvalue:.4g}, rms displacement {e.amplitude:g}, alpha {e.alpha:.4g}")
    print(f"wrote {picture}, {report}, {data}")
