"""Exploring a design space: random designs with a validity table, and per-mode sensitivities.

- Random designs: c ~ N(0, sigma^2 I_k), seeded; each is meshed by the space's narrow-band mesher
  and checked (:func:`genie_inr.mesh.mesh_validity`: one piece, closed, no self-intersection), and
  the designs are drawn in a gallery.
- Sensitivities: along each axis c_j in [-2 sigma, 2 sigma], the differentiable volume, area and
  centroid (:class:`genie_inr.design.LevelSetIntegrals`) as curves, and their gradients at c = 0.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from genie_inr.design import DesignSpace, LevelSetIntegrals
from genie_inr.errors import GenieInputError
from genie_inr.mesh import mesh_validity
from genie_inr.render import render_meshes
from genie_inr.studies.report_files import markdown_table, write_report

#: Points per axis of the sensitivity curves.
SWEEP_POINTS = 9


@dataclass(frozen=True)
class ExplorationResult:
    """What ``explore`` wrote, and the headline numbers."""

    gallery: Path
    sensitivity: Path
    report: Path
    results: Path
    valid: int
    samples: int
    seconds: float


def _plot_sensitivity(path: Path, sweep: np.ndarray, curves: dict[str, np.ndarray], k: int) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(curves)
    fig, axes = plt.subplots(k, len(names), figsize=(3.0 * len(names), 1.7 * k), squeeze=False, sharex=True)
    for j in range(k):
        for col, name in enumerate(names):
            ax = axes[j, col]
            ax.plot(sweep, curves[name][j], color="#2b6cb0", lw=1.5)
            ax.axvline(0.0, color="#999999", lw=0.6)
            ax.tick_params(labelsize=7)
            if j == 0:
                ax.set_title(name, fontsize=9)
            if col == 0:
                ax.set_ylabel(f"c_{j}", fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("c_j (SDF units)", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def explore_design_space(
    space: DesignSpace,
    out: Path,
    samples: int = 16,
    sigma: float = 0.01,
    seed: int = 0,
    resolution: int = 64,
    integral_resolution: int = 64,
    up: str = "y",
) -> ExplorationResult:
    """Write gallery.png, sensitivity.png, report.md and results.json into the folder ``out``."""
    if samples < 1:
        raise GenieInputError(f"need at least one sample, got {samples}")
    if not (np.isfinite(sigma) and sigma > 0):
        raise GenieInputError(f"sigma must be a positive number, got {sigma}")
    t0 = time.perf_counter()
    k = space.k
    C = np.random.default_rng(seed).normal(0.0, sigma, size=(samples, k))
    bounds = space.bounds()
    integrals = LevelSetIntegrals(space.field_basis, integral_resolution, reach=max(0.05, 6 * sigma))
    Ct = torch.from_numpy(C)
    volume, area, centroid = integrals.volume(Ct), integrals.area(Ct), integrals.centroid(Ct)
    rows, designs, meshes, titles = [], [], [space.mesh(np.zeros(k), resolution)], ["c = 0"]
    for i, c in enumerate(C):
        try:
            V, F = space.mesh(c, resolution)
            validity = mesh_validity(V, F)
            meshes.append((V, F))
            titles.append(f"design {i}" + ("" if validity.valid else " (invalid)"))
            check: dict[str, Any] = validity.to_dict()
        except GenieInputError as exc:  # the design has no surface at all
            check = {"pieces": 0, "closed": False, "boundary_edges": 0, "self_intersections": 0, "valid": False}
            check["error"] = str(exc)
        inside = bool(np.all(c >= bounds[:, 0]) and np.all(c <= bounds[:, 1]))
        designs.append(
            {
                "c": c.tolist(),
                **check,
                "within_bounds": inside,
                "volume": float(volume[i]),
                "area": float(area[i]),
                "centroid": centroid[i].tolist(),
                "max_field_change": integrals.max_change(Ct[i]),
            }
        )
        rows.append(
            [
                i,
                check["pieces"],
                "yes" if check["closed"] else "no",
                check["self_intersections"],
                "yes" if check["valid"] else "no",
                "yes" if inside else "no",
                float(volume[i]),
                float(area[i]),
            ]
        )
    gallery = render_meshes(meshes, out / "gallery.png", titles=titles, panel_size=260, up=up, columns=6)

    sweep = np.linspace(-2 * sigma, 2 * sigma, SWEEP_POINTS)
    zero = torch.zeros(k, dtype=torch.float64, requires_grad=True)
    v0, a0, x0 = integrals.volume(zero), integrals.area(zero), integrals.centroid(zero)
    gradients = {
        "volume": torch.autograd.grad(v0, zero, retain_graph=True)[0].tolist(),
        "area": torch.autograd.grad(a0, zero, retain_graph=True)[0].tolist(),
        "centroid": [torch.autograd.grad(x0[a], zero, retain_graph=True)[0].tolist() for a in range(3)],
    }
    curves: dict[str, np.ndarray] = {
        name: np.zeros((k, len(sweep)))
        for name in ("volume / V(0)", "area / A(0)", "centroid x", "centroid y", "centroid z")
    }
    for j in range(k):
        Cj = torch.zeros(len(sweep), k, dtype=torch.float64)
        Cj[:, j] = torch.from_numpy(sweep)
        with torch.no_grad():
            curves["volume / V(0)"][j] = (integrals.volume(Cj) / v0).numpy()
            curves["area / A(0)"][j] = (integrals.area(Cj) / a0).numpy()
            x = integrals.centroid(Cj).numpy()
        for a, name in enumerate(("centroid x", "centroid y", "centroid z")):
            curves[name][j] = x[:, a]
    sensitivity = _plot_sensitivity(out / "sensitivity.png", sweep, curves, k)
    valid = sum(1 for d in designs if d["valid"])
    seconds = time.perf_counter() - t0
    md = "\n".join(
        [
            "# Design-space exploration",
            "",
            (__doc__ or "").split("\n\n", 1)[1].strip(),
            "",
            f"k = {k} modes (Gram over N = {space.spec.num_points:,} points of {space.spec.sampling}; they hold "
            f"{space.spectrum_fraction:.4f} of its trace and {space.explained_fraction:.4f} of the head's weights), "
            f"sigma = {sigma:g}, {samples} designs, seed {seed}, meshes at {resolution}^3, integrals at "
            f"{integral_resolution}^3. {valid} of {samples} designs are valid. Run time {seconds:.1f} s.",
            "",
            markdown_table(
                ["design", "pieces", "closed", "self-intersections", "valid", "within bounds", "volume", "area"], rows
            ),
            "",
            f"![gallery]({gallery.name})",
            "",
            f"![sensitivity]({sensitivity.name})",
        ]
    )
    report, results = write_report(
        out,
        md,
        {
            "k": k,
            "sigma": sigma,
            "seed": seed,
            "resolution": resolution,
            "integral_resolution": integral_resolution,
            "sampling": space.spec.sampling,
            "n": space.spec.num_points,
            "bounds": bounds.tolist(),
            "designs": designs,
            "valid": valid,
            "base": {"volume": float(v0.detach()), "area": float(a0.detach()), "centroid": x0.detach().tolist()},
            "gradients_at_zero": gradients,
            "sweep": sweep.tolist(),
            "curves": {name: value.tolist() for name, value in curves.items()},
            "seconds": seconds,
        },
    )
    return ExplorationResult(gallery, sensitivity, report, results, valid, samples, seconds)
