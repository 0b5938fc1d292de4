"""``genie-inr study in-span``: one-shot edits toward in-span targets (paper section 4.2, Fig. 5, Table 3)."""

from __future__ import annotations

import argparse

import numpy as np

from genie_inr.cli.arguments import load_checkpoint_head, resolution
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.memory_estimate import require_study_memory
from genie_inr.demo import BUNNY_CAPTION, model_path
from genie_inr.studies import markdown_table, prepare_output_folder, run_in_span_study, write_report
from genie_inr.studies.in_span import __doc__ as IN_SPAN_DOC

HELP = "in-span one-shot edits and their CD/HD (Fig. 5, Table 3 in-span rows)"

#: The paper's Table 3, in-span rows: three edits each (CD, HD); its CD/HD conventions are not stated.
PAPER_TABLE3 = {
    "bunny": ([2.07e-5, 2.40e-5, 1.50e-5], [3.3e-3, 1.0e-3, 5.0e-4]),
    "double-torus": ([8.2e-6, 8.3e-6, 2.9e-6], [2.5e-3, 7.0e-4, 1.78e-3]),
}


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "models",
        nargs="*",
        metavar="MODEL",
        default=["bunny", "double-torus"],
        help="checkpoints or bundled model names (default: the bundled bunny and double-torus)",
    )
    p.add_argument("--edits", type=int, default=3, help="edits per model (default 3)")
    p.add_argument("--modes-per-edit", type=int, default=3, help="modes combined in each target (default 3)")
    p.add_argument("--amplitude", type=float, default=0.01, help="mode amplitude, SDF units (default 0.01)")
    p.add_argument("--n", type=int, default=100_000, help="volumetric samples (default 100000)")
    p.add_argument("--resolution", type=resolution, default=128, help="grid resolution (default 128)")
    p.add_argument("--seed", type=int, default=0, help="seed of the targets and samples (default 0)")
    p.add_argument("--out", default="study-in-span", metavar="DIR", help="output folder (default study-in-span)")
    declare_paths(p, inputs=("models",), folders=("out",))


def run(args: argparse.Namespace) -> None:
    require_study_memory(None, args.n, args.resolution)
    out = prepare_output_folder(args.out)
    sections, results = [], {}
    for name in args.models:
        path = model_path(name)
        ckpt = load_checkpoint_head(str(path), 0)
        label = name if name in PAPER_TABLE3 else path.stem
        edits, picture = run_in_span_study(
            ckpt,
            out,
            args.edits,
            args.modes_per_edit,
            20,
            args.amplitude,
            args.n,
            args.resolution,
            args.seed,
            caption=BUNNY_CAPTION if "bunny" in path.name else None,
            name=label,
        )
        paper_cd, paper_hd = PAPER_TABLE3.get(label, ([np.nan] * 3, [np.nan] * 3))
        rows = []
        for i, e in enumerate(edits):
            modes = ", ".join(f"{a:+.4f}·m{k}" for k, a in e.coefficients.items())
            pc = paper_cd[i] if i < len(paper_cd) else np.nan
            ph = paper_hd[i] if i < len(paper_hd) else np.nan
            rows.append(
                [
                    i + 1,
                    modes,
                    e.diagnostics.eta,
                    e.diagnostics.relative_residual,
                    e.distances.chamfer,
                    e.distances.hausdorff,
                    pc,
                    ph,
                ]
            )
            print(
                f"{label} edit {i + 1}: eta {e.diagnostics.eta:.10f}, CD {e.distances.chamfer:.3e}, "
                f"HD {e.distances.hausdorff:.3e}"
            )
        sections += [
            f"## {label}",
            "",
            markdown_table(
                ["edit", "target", "η", "rel. residual", "CD (ours)", "HD (ours)", "CD (paper)", "HD (paper)"], rows
            ),
            "",
            f"![{label}]({picture.name})",
            "",
        ]
        results[label] = [
            {
                "coefficients": {str(k): a for k, a in e.coefficients.items()},
                **e.diagnostics.to_dict(),
                **{f"distance_{k}": v for k, v in e.distances.to_dict().items()},
            }
            for e in edits
        ]
    md = "\n".join(
        [
            "# In-span one-shot edits",
            "",
            "Reproduces the paper's section 4.2 (Fig. 5, Table 3 in-span rows) with `genie-inr study in-span`.",
            "",
            "## Protocol",
            "",
            (IN_SPAN_DOC or "").split("\n\n", 1)[1].strip(),
            "",
            f"Settings: {args.edits} edits per model, {args.modes_per_edit} modes each among the top 20,"
            f" amplitudes ±U(0.5, 1)·{args.amplitude} (SDF units), N = {args.n:,} volumetric samples,"
            f" grid {args.resolution}³, seed {args.seed}. CD = mean d(a, B) + mean d(b, A) and HD = max of both"
            " one-sided maxima, with point-to-surface distances on 100,000 points per mesh. The paper does not state"
            " its CD/HD conventions, so its numbers are comparable to ours in order of magnitude only.",
            "",
            *sections,
            "**Reading.** The one-shot update recovers in-span targets exactly up to the ridge and float32 weight"
            " rounding; what remains in CD/HD is the difference between the float32 grid-feature field of the"
            " target and the float32 network evaluation of the edited checkpoint.",
        ]
    )
    settings = {
        k: v
        for k, v in vars(args).items()
        if k in ("models", "edits", "modes_per_edit", "amplitude", "n", "resolution", "seed")
    }
    report, data = write_report(out, md, {"settings": settings, "results": results})
    print(f"wrote {report}, {data} and figures in {out}")
