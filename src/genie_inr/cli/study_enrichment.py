"""``genie-inr study enrichment``: span enrichment by multi-head training (paper sections 4.3-4.4, Table 2)."""

from __future__ import annotations

import argparse
import time
from dataclasses import asdict

from genie_inr.cli.command_paths import declare_paths
from genie_inr.errors import GenieInputError
from genie_inr.families import FAMILIES
from genie_inr.studies import prepare_output_folder, write_report
from genie_inr.studies.enrichment import SCALES, run_enrichment_shape
from genie_inr.studies.enrichment_report import enrichment_markdown, enrichment_verdict

HELP = "span enrichment: single-head vs multi-head one-shot edits on five shapes (Table 2)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--shapes", default="ellipsoid,cylinder,sheet,sphere,torus", help="comma-separated base shapes")
    p.add_argument("--scale", choices=sorted(SCALES), default="cpu", help="cpu (minutes per shape) or paper (GPU)")
    p.add_argument("--seed", type=int, default=0, help="seed of training and samples (default 0)")
    p.add_argument("--out", default="study-enrichment", metavar="DIR", help="output folder (default study-enrichment)")
    declare_paths(p, inputs=(), folders=("out",))


def run(args: argparse.Namespace) -> None:
    shapes = [s.strip() for s in args.shapes.split(",") if s.strip()]
    unknown = [s for s in shapes if s not in FAMILIES]
    if unknown or not shapes:
        raise GenieInputError(f"unknown shape(s) {', '.join(unknown) or '(none)'}: use {', '.join(FAMILIES)}")
    out = prepare_output_folder(args.out)
    scale = SCALES[args.scale]
    c = scale.fit
    settings = (
        f"scale `{args.scale}`: {c.steps} Adam steps, batch {c.batch_size}, {c.num_points:,} training points"
        f" ({c.sampling}), {scale.num_heads} heads (base + {scale.num_heads - 1} trained modes at amplitude 0.1),"
        f" seed {args.seed}; edits on N = {scale.n:,} samples of 0.5*band:0.05+0.5*volumetric around the base,"
        f" meshes at {scale.resolution}³, distances on {scale.samples:,} points per mesh."
    )
    results = []
    for shape in shapes:
        t0 = time.perf_counter()
        r = run_enrichment_shape(shape, scale, out, args.seed)
        results.append(r)
        print(
            f"{shape}: multi-head {'better' if enrichment_verdict(r) else 'NOT better'} "
            f"({time.perf_counter() - t0:.0f} s)",
            flush=True,
        )
        # Rewritten after every shape, so a stopped run keeps what it measured.
        partial = "" if len(results) == len(shapes) else f" **Partial**: {len(results)} of {len(shapes)} shapes so far."
        report, data = write_report(
            out,
            enrichment_markdown(results, settings + partial),
            {"scale": args.scale, "seed": args.seed, "shapes": [asdict(r) for r in results], "planned": shapes},
        )
    print(f"wrote {report}, {data} and figures in {out}")
