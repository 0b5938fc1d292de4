"""``genie-inr study stability``: Gram stability under sampling (paper section 4.1, Fig. 4)."""

from __future__ import annotations

import argparse

from genie_inr.checkpoint import checkpoint_base_shape
from genie_inr.cli.arguments import load_checkpoint_head
from genie_inr.cli.command_paths import declare_paths
from genie_inr.demo import model_path
from genie_inr.studies import (
    SCALES,
    plot_band_sweep,
    plot_n_sweep,
    prepare_output_folder,
    run_stability_study,
    stability_markdown,
    write_report,
)

HELP = "Gram stability under sampling: band sweep and N sweep (Fig. 4)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("model", metavar="MODEL", help="checkpoint, or a bundled model name (bunny, double-torus)")
    p.add_argument("--out", default="study-stability", metavar="DIR", help="output folder (default study-stability)")
    p.add_argument("--scale", choices=sorted(SCALES), default="cpu", help="sample counts: cpu (minutes) or paper (GPU)")
    p.add_argument("--head", type=int, default=0, help="head whose surface the bands follow (default 0)")
    p.add_argument(
        "--base", metavar="MESH", help="base shape for the bands (default: recorded, else the zero level set)"
    )
    p.add_argument("--bias", action=argparse.BooleanOptionalAction, default=True, help="bias column in the Gram")
    p.add_argument("--seed", type=int, default=0, help="seed of all draws (default 0)")
    declare_paths(p, inputs=("model", "base"), folders=("out",))


def run(args: argparse.Namespace) -> None:
    path = model_path(args.model)
    ckpt = load_checkpoint_head(str(path), args.head)
    out = prepare_output_folder(args.out)
    scale = SCALES[args.scale]
    base = checkpoint_base_shape(ckpt, args.head, args.base)
    results = run_stability_study(ckpt, args.head, base, scale, args.bias, args.seed, progress=False)
    plot_band_sweep(results, out / "fig4a_band_sweep.png")
    plot_n_sweep(results, out / "fig4b_n_sweep.png")
    report, data = write_report(
        out,
        stability_markdown(results, scale, path.name, args.bias),
        {"model": str(path), "scale": args.scale, "bias": args.bias, "seed": args.seed, **results.to_dict()},
    )
    top = max(scale.draw_sizes)
    print(f"band sweep (top-{scale.k} similarity; agreement with volumetric / reproducibility at N = {top:,}):")
    for s in results.settings:
        print(
            f"  {s:>14}: {results.agreement[s]['similarity']:.3f} / {results.reproducibility[s][top]['similarity']:.3f}"
        )
    print(f"recommended: volumetric, N = {results.recommended_n}")
    print(f"wrote {report}, {data} and figures in {out}")
