"""The architecture study's outputs: results.json, a figure, and report.md with the tables."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from genie_inr.errors import GenieInputError  # noqa: E402
from genie_inr.io import atomic_output_path, write_json  # noqa: E402
from genie_inr.studies.architecture_study import NUMERICAL_RANK_TOLERANCE, ArchitectureResult  # noqa: E402

FIGURE_NAME = "architectures.png"


def _plot(results: Sequence[ArchitectureResult], path: Path) -> Path:
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.6))
    for r in results:
        lam = np.clip(r.eigenvalues, 0.0, None)
        axes[0].semilogy(np.arange(1, len(lam) + 1), np.maximum(lam / lam[0], 1e-18), label=f"{r.name} (D={len(lam)})")
    axes[0].set(xlabel="mode k", ylabel="lambda_k / lambda_1", title="Gram spectrum on the edit samples")
    axes[0].legend()
    names = [e.name for e in results[0].edits]
    x = np.arange(len(names))
    width = 0.8 / len(results)
    for i, r in enumerate(results):
        axes[1].bar(x + i * width, [e.eta for e in r.edits], width, label=r.name)
        color = f"C{i}"
        axes[2].bar(x + i * width, [e.unedited_chamfer_to_target for e in r.edits], width, color=color, alpha=0.25)
        axes[2].bar(x + i * width, [e.chamfer_to_target for e in r.edits], width, color=color, label=r.name)
    titles = ("eta (1 = fully realized)", "Chamfer distance to the target: before (light), after the edit")
    for ax, title in zip(axes[1:], titles, strict=True):
        ax.set_xticks(x + width * (len(results) - 1) / 2, names, rotation=20, ha="right")
        ax.set_title(title)
        ax.legend()
    axes[1].set_ylim(0.0, 1.05)
    fig.tight_layout()
    with atomic_output_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    return path


def _fmt(value: float | None, spec: str = ".3g") -> str:
    return "–" if value is None else format(value, spec)


def _distance(value: float) -> str:
    return f"{value:.4f}" if value >= 1e-4 else f"{value:.0e}"


def _markdown(results: Sequence[ArchitectureResult], setup: dict[str, object], command: str) -> str:
    scale = setup["scale"]
    assert isinstance(scale, dict)
    lines = [
        "# Architecture study: which INR is most editable?",
        "",
        f"Shape `{setup['shape']}` (Chamfer distances against `{setup['reference']}`), scale `{scale['name']}`: "
        f"about {scale['parameter_budget']:,} parameters and {scale['hidden_layers']} hidden layers each, "
        f"{scale['steps']:,} Adam steps of {scale['batch_size']:,} points from the same {scale['num_points']:,} "
        f"training points, seed {setup['seed']}, device {setup['device']}, torch {setup['torch']}. "
        f"Every edit uses the same N = {scale['edit_samples']:,} samples ({setup['edit_sampling']}), "
        f"meshes are marching cubes at {scale['resolution']}^3, Chamfer from {scale['metric_samples']:,} "
        "points per surface.",
        "",
        f"Command: `{command}`",
        "",
        "## Fit and spectrum",
        "",
        "| architecture | parameters | width | lr | fit time (s) | final loss | fit CD | rank / D | modes for 99% "
        "| effective rank | λ10/λ1 | edit setup (s) |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for r in results:
        s = r.spectrum
        lines.append(
            f"| {r.name} | {r.parameters:,} | {r.architecture['hidden_dim']} | {r.learning_rate:g} | "
            f"{r.fit_seconds:.1f} | {r.final_loss:.2e} | {r.fit_chamfer:.4f} | {s['numerical_rank']} / {s['dim']} | "
            f"{s['modes_for_99_percent']} | {s['effective_rank']:.1f} | {s['lambda_10_over_lambda_1']:.2e} | "
            f"{r.seconds_setup:.2f} |"
        )
    lines += [
        "",
        f"rank: eigenvalues of G above {NUMERICAL_RANK_TOLERANCE:g} λ1, of D = width + 1 (the bias column); "
        "modes for 99%: the fewest top modes holding 99% of trace(G); effective rank: exp(entropy of λ/Σλ).",
        "",
        "## Edits",
        "",
        "η = ‖Hδθ‖²/‖y‖² with y = target − f; η_def is η of the deformation alone (target SDF − shape SDF); "
        "CD is the Chamfer distance of the edited mesh to the target mesh (before → after the edit).",
        "",
        "| edit | in span | " + " | ".join(f"{r.name} η | {r.name} η_def | {r.name} CD" for r in results) + " |",
        "| --- | :---: | " + " | ".join("---: | ---: | ---:" for _ in results) + " |",
    ]
    for i, e in enumerate(results[0].edits):
        cells = []
        for r in results:
            o = r.edits[i]
            cells.append(
                f"{o.eta:.4f} | {_fmt(o.eta_deformation, '.3f')} | "
                f"{_distance(o.unedited_chamfer_to_target)} → {_distance(o.chamfer_to_target)}"
            )
        lines.append(f"| {e.name} | {'yes' if e.in_span else 'no'} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "Size of each update, ‖δθ‖/‖θ‖: "
        + "; ".join(f"{r.name} " + ", ".join(f"{e.update_relative:.2g}" for e in r.edits) for r in results)
        + " (edits in the order of the table).",
        "",
        "Edit time (one solve, after the shared setup): "
        + ", ".join(f"{r.name} {1e3 * float(np.mean([e.seconds_solve for e in r.edits])):.2f} ms" for r in results)
        + ".",
        "",
        f"![spectra, eta and Chamfer distance per architecture]({FIGURE_NAME})",
        "",
    ]
    return "\n".join(lines)


def write_architecture_report(
    results: Sequence[ArchitectureResult],
    setup: dict[str, object],
    out_dir: str | os.PathLike[str],
    command: str = "genie-inr study architectures",
) -> dict[str, Path]:
    """Write ``results.json``, ``architectures.png`` and ``report.md`` into ``out_dir`` (created if missing).

    Returns
    -------
    dict with the paths under the keys ``json``, ``figure`` and ``report``.
    """
    if not results:
        raise GenieInputError("no architecture results to report")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise GenieInputError(f"study output path exists and is not a folder: {out}")
    out.mkdir(parents=True, exist_ok=True)
    json_path = write_json(
        out / "results.json", {"setup": setup, "command": command, "results": [r.to_dict() for r in results]}
    )
    figure = _plot(results, out / FIGURE_NAME)
    report = out / "report.md"
    with atomic_output_path(report) as tmp:
        tmp.write_text(_markdown(results, setup, command), encoding="utf-8")
    return {"json": json_path, "figure": figure, "report": report}
