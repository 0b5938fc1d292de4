"""report.md of the method comparison: our Table 4 beside the paper's, and the ratios to GENIE in each."""

from __future__ import annotations

from pathlib import Path

from genie_inr.baselines import METHOD_LABELS, SAME_ITERATES
from genie_inr.io import atomic_output_path
from genie_inr.studies.method_comparison import ComparisonResult

#: Table 4 of the paper (bunny, six target interpolations, averaged): seconds, CD, HD.
PAPER_TABLE4 = {
    "genie": (0.0350, 0.0079, 0.0339),
    "bs-last": (17.400, 0.0277, 0.1890),
    "gd-sdf-last": (1.4700, 0.0099, 0.0657),
    "gd-bs-last": (5.0700, 0.0378, 0.1940),
    "gd-bs-all": (7.9400, 0.6010, 1.4090),
}


#: GD-BS (all) counts as fractured when its mean CD exceeds this multiple of the unedited model's.
FRACTURED = 10.0


def _order(values: dict[str, float]) -> list[str]:
    return sorted(values, key=lambda m: values[m])


def ordering_sentences(result: ComparisonResult) -> list[str]:
    """Return plain statements of where our ordering of the methods agrees with the paper's, and where not."""
    every = result.averages()
    avg = {m: a for m, a in every.items() if m in PAPER_TABLE4}
    lines = []
    for column, key, index in (("CD", "chamfer", 1), ("HD", "hausdorff", 2), ("time", "seconds", 0)):
        ours = _order({m: a[key] for m, a in avg.items()})
        paper = _order({m: PAPER_TABLE4[m][index] for m in avg})
        verdict = "the same as" if ours == paper else "different from"
        lines.append(
            f"- {column}, best to worst: ours {' < '.join(ours)}; paper {' < '.join(paper)} ({verdict} the paper's)."
        )
    for variant, paper_note in (("gd-sdf-last", " (paper 42x)"), ("gd-sdf-last-cached", "")):
        if "genie" not in every or variant not in every:
            continue
        g, s = every["genie"], every[variant]
        speed = s["seconds"] / g["seconds"]
        goal = speed >= 50 and g["chamfer"] <= s["chamfer"]
        paper_cd = " (paper 1.25)" if paper_note else ""
        lines.append(
            f"- GENIE vs {METHOD_LABELS[variant]}: {speed:.1f}x faster{paper_note}, CD ratio {variant}/GENIE "
            f"{s['chamfer'] / g['chamfer']:.3f}{paper_cd}; the goal (>= 50x faster at equal or lower CD) is "
            f"{'met' if goal else 'not met'} against it in this run."
        )
    unedited = [u["chamfer"] for u in result.unedited.values()]
    if "gd-bs-all" in every and unedited:
        cd, cd0 = every["gd-bs-all"]["chamfer"], sum(unedited) / len(unedited)
        rows = [r for r in result.rows if r.method == "gd-bs-all"]
        verdict = (
            f"fractured (CD {cd:.4f}, {cd / cd0:.0f}x the unedited model's {cd0:.4f}; the paper's 'manifold "
            "fracturing')"
            if cd > FRACTURED * cd0
            else f"did not fracture (CD {cd:.4f}, unedited {cd0:.4f})"
        )
        trials = ", ".join(
            f"lr {t['learning_rate']:g}: CD {t['chamfer']:.4f}"
            for t in result.learning_rate_trials.get("gd-bs-all", [])
        )
        lines.append(
            f"- GD-BS (all) at its chosen lr {rows[0].learning_rate:g} {verdict}. On the first target the grid gave "
            f"{trials}: whether the whole network fractures depends on the step size."
        )
    return lines


def write_comparison_report(path: Path, result: ComparisonResult, command: str, machine: str) -> Path:
    """Write report.md for ``result``; ``command`` produced it, ``machine`` describes where it ran."""
    cfg = result.config
    avg = result.averages()
    g = avg.get("genie")
    lines = [
        "# Edit methods compared (paper Sec. 4.6, Table 4)",
        "",
        f"Produced by `{command}` in {result.seconds:.0f} s on {machine} (torch device `{result.device}`).",
        "",
        *(
            [f"**Partial results**: {done} of {result.num_targets} targets measured so far.", ""]
            if (done := len(result.unedited)) < result.num_targets
            else []
        ),
        f"Every method edits head {cfg.head} toward each target from the same N = {cfg.edit_samples:,} samples "
        f"(`{cfg.sampling}` around the model's zero level set) and the target's SDF there (queried once per "
        "target, timed apart, not in any method's time). Boundary-sensitivity methods use up to "
        f"M = {cfg.surface_points:,} surface points (Newton projection of the samples) and closest-point queries "
        f"to the target, inside their time. Gradient methods: {cfg.steps} Adam steps; learning rate from a grid "
        "(last layer "
        + ", ".join(f"{x:g}" for x in cfg.last_layer_learning_rates)
        + "; all parameters "
        + ", ".join(f"{x:g}" for x in cfg.all_parameter_learning_rates)
        + "), the lowest final objective on the first target. Before its first timed run on each model, every "
        "method ran untimed: the grid runs, a full run (GENIE, BS-L), or a 5-step run when its learning rate was "
        "already known. "
        "GD-SDF (last) and GD-BS (last) run as fine-tuning loops (the frozen trunk forward at every step); "
        "GD-SDF (last, cached features) runs the same Adam iterates on features computed once, so it shares "
        "GD-SDF (last)'s learning rate and, up to float32 rounding, its result: only the cost differs. "
        f"Meshes at {cfg.resolution}^3; CD / HD are point-to-surface (docs/conventions.md), "
        f"{cfg.metric_samples:,} samples per surface, normalized frame.",
        "",
        "Models edited (each toward its own targets): "
        + "; ".join(
            f"{model} ({', '.join(dict.fromkeys(r.target for r in result.rows if r.model == model))})"
            for model in dict.fromkeys(r.model for r in result.rows)
        )
        + ".",
        "",
        "## Table 4: averages over the targets",
        "",
        "| method | paper time (s) | paper CD | paper HD | ours time (s), mean | ours, median | ours CD | ours HD |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for method, a in avg.items():
        label = next(r.label for r in result.rows if r.method == method)
        p = PAPER_TABLE4.get(method)
        paper = f"{p[0]:.4g} | {p[1]:.4f} | {p[2]:.4f}" if p else "| |"
        lines.append(
            f"| {label} | {paper} | {a['seconds']:.4g} | {a['seconds_median']:.4g} | "
            f"{a['chamfer']:.4f} | {a['hausdorff']:.4f} |"
        )
    unedited_cd = sum(u["chamfer"] for u in result.unedited.values()) / max(len(result.unedited), 1)
    unedited_hd = sum(u["hausdorff"] for u in result.unedited.values()) / max(len(result.unedited), 1)
    lines += [f"| unedited model | | | | | | {unedited_cd:.4f} | {unedited_hd:.4f} |", ""]
    if g:
        lines += [
            "## Ratios to GENIE (cold), ours and the paper's",
            "",
            "| method | time ratio ours | time ratio paper | CD ratio ours | CD ratio paper | HD ratio ours "
            "| HD ratio paper |",
            "| --- | --- | --- | --- | --- | --- | --- |",
        ]
        pg = PAPER_TABLE4["genie"]
        for method, a in avg.items():
            p = PAPER_TABLE4.get(method)
            label = next(r.label for r in result.rows if r.method == method)
            paper = (
                f"{p[0] / pg[0]:.1f}x | {a['chamfer'] / g['chamfer']:.2f} | {p[1] / pg[1]:.2f} | "
                f"{a['hausdorff'] / g['hausdorff']:.2f} | {p[2] / pg[2]:.2f}"
                if p
                else f" | {a['chamfer'] / g['chamfer']:.2f} | | {a['hausdorff'] / g['hausdorff']:.2f} |"
            )
            lines.append(f"| {label} | {a['seconds'] / g['seconds']:.3g}x | {paper} |")
        lines += ["", "## Where the ordering agrees or disagrees", "", *ordering_sentences(result), ""]
    lines += ["## Per target", "", "| target | model | method | time (s) | CD | HD | lr | final loss | M |"]
    lines.append("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in result.rows:
        if r.method == result.rows[0].method:  # the target's first row: the unedited model before it
            u = result.unedited[r.target]
            lines.append(f"| {r.target} | {r.model} | unedited | | {u['chamfer']:.4f} | {u['hausdorff']:.4f} | | | |")
        lr = "" if r.learning_rate is None else f"{r.learning_rate:g}"
        loss = "" if r.final_loss is None else f"{r.final_loss:.2e}"
        m = "" if r.num_surface_points is None else str(r.num_surface_points)
        lines.append(
            f"| {r.target} | {r.model} | {r.label} | {r.seconds:.4g} | {r.chamfer:.4f} | {r.hausdorff:.4f} "
            f"| {lr} | {loss} | {m} |"
        )
    lines += ["", "## Learning-rate grid (first target)", "", "| searched on | used by | lr | final objective | CD |"]
    lines.append("| --- | --- | --- | --- | --- |")
    for method, trials in result.learning_rate_trials.items():
        users = [m for m in dict.fromkeys(r.method for r in result.rows) if SAME_ITERATES.get(m, m) == method]
        used_by = ", ".join(METHOD_LABELS[m] for m in users)
        for t in trials:
            lines.append(
                f"| {METHOD_LABELS[method]} | {used_by} | {t['learning_rate']:g} | {t['final_loss']:.3e} | "
                f"{t['chamfer']:.4f} |"
            )
    if result.figure:
        lines += ["", f"![every method toward the first target]({result.figure})"]
    with atomic_output_path(path) as tmp:
        tmp.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
