"""Benchmark: the one-shot edit against gradient descent on the last layer, side by side.

    python bench/edit_vs_gradient_descent.py [--n 100000] [--repeats 5] [--json out.json]

On the bundled bunny model (`quick` preset), for two targets:

- in span: a combination of three Gram modes (the demo's);
- out of span: the bunny squeezed to 90% of its height (y), a mesh target;

it times, on the same N samples (`0.5*band:0.05+0.5*volumetric` around the scan):

- features: H at the samples (network evaluation), computed once and shared by both methods;
- GENIE cold: Gram G = H^T H, eigendecomposition, the solve and diagnostics, from cached features;
- GENIE warm: the update alone (H^T y and a back-substitution) with G and its factorization
  cached; "warm + diagnostics" adds eta and the residual (one more pass over H when the residual
  is tiny, as for in-span targets, to keep its digits);
- GD: 400 full-batch Adam steps on the last layer (129 parameters) minimizing the mean squared
  SDF residual on the same cached features (float32, as a fine-tuning loop would), for learning
  rates 1e-3, 1e-2 and 1e-1; the best (lowest final loss) is reported.

Each result is meshed from cached grid features at 128^3 and measured (point-to-surface CD/HD,
100,000 points) against the target: the target field's mesh (in span) or the squeezed closed
bunny (out of span). Times are medians over ``--repeats`` runs.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np
import torch

from genie_inr.checkpoint import bundled_bunny_checkpoint, load_checkpoint
from genie_inr.demo.edit_demo import IN_SPAN_MODES, SQUEEZE, squeezed
from genie_inr.edit import EditSession, mode_target
from genie_inr.gram import feature_matrix
from genie_inr.mesh import grid_features
from genie_inr.metrics import surface_distances
from genie_inr.model import head_parameters
from genie_inr.sampling import EDIT_SAMPLING, parse_distribution, sample_points
from genie_inr.shapes import make_shape
from genie_inr.studies import machine_description

GD_STEPS = 400
GD_LEARNING_RATES = (1e-3, 1e-2, 1e-1)


def gradient_descent(H: torch.Tensor, y: torch.Tensor, lr: float) -> tuple[np.ndarray, float, float]:
    """Adam on dtheta for mean((H dtheta - y)^2); return dtheta, final loss and seconds."""
    delta = torch.zeros(H.shape[1], dtype=H.dtype, requires_grad=True)
    optimizer = torch.optim.Adam([delta], lr=lr)
    t0 = time.perf_counter()
    for _ in range(GD_STEPS):
        optimizer.zero_grad(set_to_none=True)
        loss = torch.mean((H @ delta - y) ** 2)
        loss.backward()
        optimizer.step()
    seconds = time.perf_counter() - t0
    with torch.no_grad():
        final = float(torch.mean((H @ delta - y) ** 2))
    return delta.detach().double().numpy(), final, seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json")
    args = parser.parse_args()

    model = load_checkpoint(bundled_bunny_checkpoint()).model
    scan = make_shape("bunny")
    X = sample_points(scan, parse_distribution(EDIT_SAMPLING), args.n, seed=0)
    theta = head_parameters(model, 0)
    grid = grid_features(model, 128)

    t0 = time.perf_counter()
    H = feature_matrix(model, X, order="F")
    seconds_features = time.perf_counter() - t0
    # Cold: Gram, eigendecomposition and factorization from the cached features, repeated;
    # the last session serves the warm runs.
    cold_setup = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        session = EditSession(model, X, features=H)
        cold_setup.append(time.perf_counter() - t0)

    squeeze_target = squeezed(scan, SQUEEZE)
    closed_target = squeezed(make_shape("bunny-closed"), SQUEEZE)
    in_span_delta = sum(
        (a / session.modes.mode_rms(k) * session.modes.vectors[:, k] for k, a in IN_SPAN_MODES.items()),
        np.zeros(session.modes.dim),
    )
    targets = {
        "in span (3 modes)": (mode_target(session.H, session.modes, IN_SPAN_MODES), grid.mesh(theta + in_span_delta)),
        "out of span (squeeze 0.9)": (
            squeeze_target.signed_distance(X) - session.head_output(0),
            (closed_target.V, closed_target.F),
        ),
    }
    H32 = torch.from_numpy(session.H.astype(np.float32))
    rows = []
    for name, (y, (VT, FT)) in targets.items():
        warm, warm_diag = [], []
        for _ in range(args.repeats):
            result = session.solve(y, head=0)
            warm.append(result.diagnostics.seconds_solve)
            warm_diag.append(result.diagnostics.seconds_solve + result.diagnostics.seconds_diagnostics)
        cold = [s + w for s, w in zip(cold_setup, warm_diag, strict=True)]
        d_genie = surface_distances(VT, FT, *grid.mesh(theta + result.delta))
        y32 = torch.from_numpy(y.astype(np.float32))
        gd_runs = {lr: gradient_descent(H32, y32, lr) for lr in GD_LEARNING_RATES}
        best_lr = min(gd_runs, key=lambda lr: gd_runs[lr][1])
        gd_times = [gradient_descent(H32, y32, best_lr)[2] for _ in range(max(1, args.repeats // 2))]
        gd_times.append(gd_runs[best_lr][2])
        d_gd = surface_distances(VT, FT, *grid.mesh(theta + gd_runs[best_lr][0]))
        row = {
            "target": name,
            "eta": result.diagnostics.eta,
            "features_seconds": seconds_features,
            "genie_warm_seconds": statistics.median(warm),
            "genie_warm_diagnostics_seconds": statistics.median(warm_diag),
            "genie_cold_seconds": statistics.median(cold),
            "genie_chamfer": d_genie.chamfer,
            "genie_hausdorff": d_genie.hausdorff,
            "gd_seconds": statistics.median(gd_times),
            "gd_learning_rate": best_lr,
            "gd_final_losses": {str(lr): gd_runs[lr][1] for lr in GD_LEARNING_RATES},
            "gd_chamfer": d_gd.chamfer,
            "gd_hausdorff": d_gd.hausdorff,
        }
        rows.append(row)
        print(json.dumps(row), flush=True)

    machine = machine_description("cpu")
    print(
        f"\nmachine: {machine}; N = {args.n}; {EDIT_SAMPLING}; medians of {args.repeats} runs; "
        f"features (shared, not in the times below): {seconds_features:.3f} s\n"
    )
    print("| target | method | time (s) | speed-up vs GD | CD | HD |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        gd = r["gd_seconds"]
        genie = (r["genie_chamfer"], r["genie_hausdorff"])
        for label, seconds, (cd, hd) in (
            ("GENIE warm", r["genie_warm_seconds"], genie),
            ("GENIE warm + diagnostics", r["genie_warm_diagnostics_seconds"], genie),
            ("GENIE cold", r["genie_cold_seconds"], genie),
            (f"GD, 400 Adam steps, lr {r['gd_learning_rate']:g}", gd, (r["gd_chamfer"], r["gd_hausdorff"])),
        ):
            print(f"| {r['target']} | {label} | {seconds:.4f} | {gd / seconds:.1f}x | {cd:.5f} | {hd:.4f} |")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            json.dump({"machine": machine, "n": args.n, "rows": rows}, handle, indent=2)


if __name__ == "__main__":
    main()
