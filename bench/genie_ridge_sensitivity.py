"""Benchmark: how GENIE's CD / HD on the six Table 4 targets depend on the ridge, beside GD-SDF (last).

    python bench/genie_ridge_sensitivity.py [--n 50000] [--ridges 1e-12,1e-9,1e-7,1e-6,1e-5,1e-4]
        [--resolution 128] [--metric-samples 100000] [--json out.json]

On the bundled bunny model, from the same N samples as ``genie-inr study compare`` (same
distribution and seed) and each target's SDF there: the one-shot edit for every relative ridge
(gamma = ridge x lambda_max of the Gram; the library's default is 1e-12), and GD-SDF (last) as 400
Adam steps on cached features at its grid-chosen learning rate (the iterates of the fine-tuning
loop; its cost is not timed here). Meshes at ``resolution``^3 from grid features; point-to-surface
CD / HD with ``metric-samples`` points per surface. The ridge is not tuned on these numbers: they
show how much of a CD gap between the two is a matter of regularization, since 400 Adam steps from
zero act as one.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from genie_inr.baselines import MethodSettings, edit_with_method
from genie_inr.checkpoint import bundled_bunny_checkpoint, load_checkpoint
from genie_inr.edit import EditSession
from genie_inr.gram import feature_matrix
from genie_inr.mesh import grid_features, model_surface_shape
from genie_inr.metrics import surface_distances
from genie_inr.model import head_parameters
from genie_inr.sampling import parse_distribution, sample_points
from genie_inr.shapes import make_shape
from genie_inr.studies import ComparisonConfig, ear_edit_targets
from genie_inr.studies.method_comparison import best_learning_rate
from genie_inr.studies.scales import LAST_LAYER_LEARNING_RATES


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=50_000)
    parser.add_argument("--ridges", default="1e-12,1e-9,1e-7,1e-6,1e-5,1e-4")
    parser.add_argument("--resolution", type=int, default=128)
    parser.add_argument("--metric-samples", type=int, default=100_000)
    parser.add_argument("--json")
    args = parser.parse_args()
    ridges = [float(r) for r in args.ridges.split(",")]
    config = ComparisonConfig(edit_samples=args.n)

    model = load_checkpoint(bundled_bunny_checkpoint()).model
    surface = model_surface_shape(model, 0, min(args.resolution, 128))
    X = sample_points(surface, parse_distribution(config.sampling), args.n, config.seed)
    H = feature_matrix(model, X, order="F")
    sessions = {r: EditSession(model, X, ridge=r, features=H) for r in ridges}
    grid = grid_features(model, args.resolution)
    theta0 = head_parameters(model, 0)
    settings = MethodSettings()
    rows = []
    lr = None
    for target in ear_edit_targets(make_shape("bunny-closed")):
        values = target.signed_distance(X)
        y = values - H @ theta0

        def distances(theta: np.ndarray, t=target) -> tuple[float, float]:  # type: ignore[no-untyped-def]
            d = surface_distances(t.V, t.F, *grid.mesh(theta), n=args.metric_samples, seed=0)
            return d.chamfer, d.hausdorff

        if lr is None:  # GD's learning rate: the lowest final objective on the first target, as in the study
            fits = {
                r: edit_with_method("gd-sdf-last-cached", model, X, values, target.signed_distance, settings, r)
                for r in LAST_LAYER_LEARNING_RATES
            }
            lr = best_learning_rate(
                [{"learning_rate": r, "final_loss": float(fits[r].final_loss)} for r in fits]  # type: ignore[arg-type]
            )
        gd = edit_with_method("gd-sdf-last-cached", model, X, values, target.signed_distance, settings, lr)
        assert gd.theta is not None
        row: dict[str, object] = {"target": target.name, "gd_sdf_last": distances(gd.theta)}
        for r, session in sessions.items():
            edit = session.solve(y, head=0)
            row[f"{r:g}"] = (*distances(theta0 + edit.delta), edit.diagnostics.eta)
        rows.append(row)
        print(row, flush=True)
    print(f"\nN = {args.n}, meshes {args.resolution}^3, GD-SDF (last) lr {lr:g}; CD / HD averaged over 6 targets")
    print("| method | ridge (x lambda_max) | mean CD | mean HD | mean eta |")
    print("|---|---|---|---|---|")
    for r in ridges:
        cd, hd, eta = (float(np.mean([row[f"{r:g}"][i] for row in rows])) for i in range(3))  # type: ignore[index]
        print(f"| GENIE | {r:g} | {cd:.5f} | {hd:.4f} | {eta:.4f} |")
    cd, hd = (float(np.mean([row["gd_sdf_last"][i] for row in rows])) for i in range(2))  # type: ignore[index]
    print(f"| GD-SDF (last), 400 Adam steps | | {cd:.5f} | {hd:.4f} | |")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            json.dump({"n": args.n, "learning_rate": lr, "rows": rows}, handle, indent=2)


if __name__ == "__main__":
    main()
