"""Figures (Fig. 4a, 4b) and report.md of the stability study."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from genie_inr.io import atomic_output_path
from genie_inr.studies.report_files import markdown_table
from genie_inr.studies.stability import StabilityResults, StabilityScale


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_band_sweep(results: StabilityResults, path: Path) -> Path:
    """Fig. 4a: similarity of the top-k modes against the band setting, both measures."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 6.0), dpi=120)
    x = np.arange(len(results.settings))
    ax.plot(
        x,
        [results.agreement[s]["similarity"] for s in results.settings],
        "o-",
        lw=2,
        label="agreement with volumetric reference (subspace similarity)",
    )
    ax.plot(
        x,
        [results.agreement[s]["mode_correlation"] for s in results.settings],
        "o--",
        label="agreement with volumetric reference (mean |cos|, matched modes)",
    )
    sizes = sorted(next(iter(results.reproducibility.values())))
    for n in sizes:
        ax.plot(
            x,
            [results.reproducibility[s][n]["similarity"] for s in results.settings],
            "s:",
            label=f"reproducibility, two draws of N = {n:,}",
        )
    ax.set_xticks(x, [s.replace("band:", "band σ=") for s in results.settings], rotation=20)
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("sampling distribution (thin band → thick band → volumetric)")
    ax.set_ylabel("similarity of the top-10 modes")
    ax.set_title("Gram stability under sampling (Fig. 4a)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.28), ncol=1, frameon=False)
    fig.tight_layout()
    with atomic_output_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return path


def plot_n_sweep(results: StabilityResults, path: Path) -> Path:
    """Fig. 4b: top-k eigenspace similarity to the largest-N reference against N (volumetric)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.5), dpi=120)
    for k, series in results.n_sweep.items():
        ns = sorted(series)[:-1]  # the reference itself is 1 by definition
        ax.semilogx(ns, [series[n] for n in ns], "o-", label=f"top-{k} eigenspace")
    ax.axhline(0.99, color="grey", lw=1, ls="--", label="0.99")
    ax.set_xlabel("number of volumetric samples N")
    ax.set_ylabel("similarity to the largest-N reference")
    ax.set_title("Convergence with N, volumetric sampling (Fig. 4b)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    with atomic_output_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return path


def stability_markdown(results: StabilityResults, scale: StabilityScale, model_name: str, bias: bool) -> str:
    """Return report.md: definitions, the paper's claims, our numbers, and what they support."""
    largest_draw = max(scale.draw_sizes)
    agreement = [results.agreement[s]["similarity"] for s in results.settings]
    repro_top = [results.reproducibility[s][largest_draw]["similarity"] for s in results.settings]
    band_rows = []
    for s in results.settings:
        row = [s, results.agreement[s]["similarity"], results.agreement[s]["mode_correlation"]]
        row += [results.reproducibility[s][n]["similarity"] for n in scale.draw_sizes]
        band_rows.append(row)
    n_rows = []
    for n in sorted(next(iter(results.n_sweep.values()))):
        n_rows.append([f"{n:,}"] + [results.n_sweep[k][n] for k in scale.ks])
    reading = _reading(results.settings, agreement, repro_top, largest_draw)
    rec = results.recommended_n
    lines = [
        f"# Gram stability under sampling: {model_name}",
        "",
        "Reproduces the paper's section 4.1 (Fig. 4) with `genie-inr study stability`.",
        "",
        "## Definitions",
        "",
        f"- Gram G = HᵀH of the penultimate features ({'with' if bias else 'without'} the constant bias column),"
        " accumulated in float64; modes are its eigenvectors, largest eigenvalue first.",
        "- *Subspace similarity* of two top-k mode sets U_a, U_b: ‖U_aᵀU_b‖_F² / k, in [0, 1], invariant to signs"
        " and to rotations inside the subspace.",
        "- *Mode correlation*: mean over the top k of |u_a,i · u_b,i| for same-rank eigenvectors (sensitive to"
        " near-degenerate eigenvalues swapping order).",
        "- `band:σ` draws surface points and moves them along the normal by t ~ N(0, σ²); `volumetric` is uniform in"
        " [-1, 1]³.",
        f"- *Agreement*: one draw of N = {largest_draw:,} against a volumetric reference of"
        f" N = {scale.reference_size:,}. *Reproducibility*: two independent draws of the same distribution.",
        "",
        "## (a) Band-width sweep (top 10 modes)",
        "",
        'Paper: *"As bandwidth increases, correlations among the leading modes increase monotonically."*',
        "",
        markdown_table(
            ["sampling", "agreement (similarity)", "agreement (mode corr.)"]
            + [f"reproducibility N={n:,}" for n in scale.draw_sizes],
            band_rows,
        ),
        "",
        "![Fig. 4a](fig4a_band_sweep.png)",
        "",
        f"**Reading.** {reading}",
        "",
        "## (b) Convergence with N (volumetric)",
        "",
        'Paper: *"the leading Gram eigenspaces converge rapidly as N increases"* (largest-N reference).',
        "",
        markdown_table(["N"] + [f"top-{k} similarity" for k in scale.ks], n_rows),
        "",
        "![Fig. 4b](fig4b_n_sweep.png)",
        "",
        (
            f"**Recommended sampling for this model:** volumetric with N = {rec:,}, the smallest N of the sweep whose"
            " top-10 similarity to the reference is ≥ 0.99."
            if rec is not None
            else "**No N of the sweep reached a top-10 similarity of 0.99**: use more samples."
        ),
        "Higher modes converge more slowly; check the top-20 and top-40 columns before trusting them.",
    ]
    return "\n".join(lines)


def _reading(settings: list[str], agreement: list[float], repro_top: list[float], n: int) -> str:
    """Say, from the numbers, which reading of the paper's claim they support."""
    dips = [
        f"{settings[i + 1]} ({agreement[i + 1]:.3f}) after {settings[i]} ({agreement[i]:.3f})"
        for i in range(len(agreement) - 1)
        if agreement[i + 1] < agreement[i] - 1e-9
    ]
    rises = agreement[-1] > agreement[0]
    if not dips:
        trend = "rises monotonically"
    elif rises:
        trend = "rises overall but not monotonically: it dips at " + "; ".join(dips)
    else:
        trend = "does not rise"
    text = (
        f"Agreement with the volumetric reference goes from {agreement[0]:.2f} (thinnest band) to {agreement[-2]:.2f}"
        f" (thickest band) and {agreement[-1]:.2f} (a second volumetric draw); it {trend}. Draw-to-draw"
        f" reproducibility at N = {n:,} lies between {min(repro_top):.3f} and {max(repro_top):.3f}. "
    )
    reproducible = min(repro_top) >= 0.98
    if rises and reproducible:
        text += (
            "So our numbers support the paper's claim read as *agreement with the global (volumetric) modes*"
            + (" (up to the dip noted)" if dips else "")
            + ": a thin band gives modes that are reproducible but different, because it weights only the features"
            " near the surface. They do not support it read as *reproducibility*, which is high for every band at"
            " this N and drops only at small N."
        )
    elif rises:
        text += "Both readings move in the paper's direction: agreement rises, and some settings are not reproducible."
    else:
        text += "Our numbers do not show the paper's rise; see the table."
    return text
