"""Acceptance measurements of the design space, on the bundled bunny; writes a JSON record.

    PYTHONPATH=src python bench/design_space_acceptance.py --out bench-design.json

1. In span: a three-mode ``edit --amplitudes`` of the bunny, 20,000 points sampled on its 128^3 mesh,
   recovered by ``edit --points`` (whole last layer; 20 modes; with and without normals); the
   point-to-surface Chamfer distance of each result's 128^3 mesh to the target mesh.
2. Out of span: the bunny's 128^3 mesh stretched by 10% along x and squeezed by 8% along y about
   its centroid, half of the 20,000 points (z > median), Gaussian noise of 1% of the shape's extent
   (sigma = 0.018) and 5%
   outliers uniform in [-1, 1]^3; ``edit --points`` plain and ``--robust``, and GD-SDF (last) with 400
   Adam steps on the same rows (learning rate from {1e-3, 1e-2, 1e-1}, lowest final loss); CD to the
   deformed bunny.
3. Optimization: volume +10% (the ratio of the differentiable volumes), alone and with 8 points of
   the ears fixed, by L-BFGS; the 128^3 meshed volume against 1.1 x the base's.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np
import torch
import trimesh

import genie_inr as gi
from genie_inr.baselines import fine_tune_last_layer
from genie_inr.cli.main import main as cli
from genie_inr.demo import bundled_bunny_checkpoint
from genie_inr.design import CoefficientConstraint, DesignSpace, LevelSetIntegrals, PointDistances, optimize
from genie_inr.edit import edited_copy
from genie_inr.gram import feature_matrix
from genie_inr.mesh import extract_mesh
from genie_inr.metrics import surface_distances
from genie_inr.model import head_parameters
from genie_inr.sampling import surface_points_with_normals

R = 128


def cd(model, V, F) -> dict:
    Vm, Fm = extract_mesh(model, R)
    d = surface_distances(Vm, Fm, V, F)
    return {"chamfer": d.chamfer, "hausdorff": d.hausdorff}


def point_edit(tmp: Path, scan: Path, name: str, extra: list[str]) -> tuple[gi.Checkpoint, dict]:
    out, js = tmp / f"{name}.safetensors", tmp / f"{name}.json"
    t = time.perf_counter()
    assert (
        cli(["edit", str(bundled_bunny_checkpoint()), "--points", str(scan), "-o", str(out), "--json", str(js), *extra])
        == 0
    )
    rec = json.loads(js.read_text())
    rec["seconds_wall"] = time.perf_counter() - t
    return gi.load_checkpoint(out), rec


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="bench-design.json")
    ap.add_argument("--skip", default="", help="comma-separated parts to skip: span,out,opt")
    args = ap.parse_args()
    skip = set(filter(None, args.skip.split(",")))
    ckpt = gi.load_checkpoint(bundled_bunny_checkpoint())
    norm = ckpt.normalization
    results: dict = {"resolution": R}
    tmp = Path(tempfile.mkdtemp())
    if "span" not in skip:
        target_path = tmp / "target.safetensors"
        modes = "0=0.01,3=-0.008,7=0.006"
        assert cli(["edit", str(bundled_bunny_checkpoint()), "--amplitudes", modes, "-o", str(target_path)]) == 0
        target = gi.load_checkpoint(target_path).model
        Vt, Ft = extract_mesh(target, R)
        P, N = surface_points_with_normals(Vt, Ft, 20_000, 1)
        scan = tmp / "scan.npy"
        np.save(scan, np.concatenate([norm.to_original(P), N], axis=1))
        span = {"modes": modes, "points": 20_000, "base_to_target": cd(ckpt.model, Vt, Ft)}
        for name, extra in (
            ("last_layer", []),
            ("last_layer_normals", ["--normals"]),
            ("modes20", ["--num-modes", "20"]),
        ):
            model, rec = point_edit(tmp, scan, name, extra)
            span[name] = {**cd(model.model, Vt, Ft), **rec["diagnostics"], "seconds_wall": rec["seconds_wall"]}
            print("span", name, span[name]["chamfer"], flush=True)
        results["in_span"] = span
    if "out" not in skip:
        Vb, Fb = extract_mesh(ckpt.model, R)
        centre = Vb.mean(axis=0)
        Vd, Fd = centre + (Vb - centre) * [1.10, 0.92, 1.0], Fb
        rng = np.random.default_rng(2)
        P, N = surface_points_with_normals(Vd, Fd, 20_000, 2)
        half = P[:, 2] > np.median(P[:, 2])
        P = P[half] + rng.normal(0.0, 0.018, size=(int(half.sum()), 3))
        outliers = rng.uniform(-1, 1, size=(int(round(0.05 * len(P))), 3))
        scan_pts = np.concatenate([P, outliers])
        scan = tmp / "partial.npy"
        np.save(scan, norm.to_original(scan_pts))
        out = {
            "points": len(scan_pts),
            "inliers": len(P),
            "outliers": len(outliers),
            "noise_sigma": 0.018,
            "base_to_deformed": cd(ckpt.model, Vd, Fd),
        }
        for name, extra in (
            ("plain", ["--model-normals"]),
            ("robust", ["--model-normals", "--robust"]),
            ("plain_no_normal_rows", []),
            ("robust_no_normal_rows", ["--robust"]),
        ):
            model, rec = point_edit(tmp, scan, name, extra)
            out[name] = {**cd(model.model, Vd, Fd), **rec["diagnostics"], "seconds_wall": rec["seconds_wall"]}
            print("out", name, out[name]["chamfer"], flush=True)
        t = time.perf_counter()
        H = torch.from_numpy(feature_matrix(ckpt.model, scan_pts)).float()
        theta = head_parameters(ckpt.model, 0)
        y = torch.from_numpy(-(H.double().numpy() @ theta)).float()
        fits = [fine_tune_last_layer(H, y, lr, 400) for lr in (1e-3, 1e-2, 1e-1)]
        best = min((f for f in fits if np.isfinite(f.final_loss)), key=lambda f: f.final_loss)
        gd = edited_copy(ckpt.model, 0, best.delta)
        out["gd_sdf_last_400"] = {
            **cd(gd, Vd, Fd),
            "learning_rate": best.learning_rate,
            "final_loss": best.final_loss,
            "seconds": time.perf_counter() - t,
        }
        print("out gd", out["gd_sdf_last_400"]["chamfer"], flush=True)
        results["out_of_span"] = out
    if "opt" not in skip:
        t = time.perf_counter()
        space = DesignSpace(ckpt, k=20, n=100_000)
        q = LevelSetIntegrals(space.field_basis, 96, reach=0.1)
        V0, F0 = space.mesh(np.zeros(20), R)
        vol0 = trimesh.Trimesh(V0, F0).volume
        ears = V0[V0[:, 1] > V0[:, 1].max() - 0.1]
        ears = ears[np.random.default_rng(0).choice(len(ears), 8, replace=False)]
        v0 = q.volume(torch.zeros(20, dtype=torch.float64)).detach()
        setup = time.perf_counter() - t
        opt = {"setup_seconds": setup, "base_meshed_volume": vol0, "base_smooth_volume": float(v0)}
        for name, cons in (("volume", []), ("volume_ears_fixed", [CoefficientConstraint.fixed_points(space, ears)])):
            r = optimize(
                space, lambda c: (q.volume(c) / v0 - 1.1) ** 2, constraints=cons, bounds=None if cons else "auto"
            )
            V, F = space.mesh(r.c, R)
            meshed = trimesh.Trimesh(V, F).volume
            ear_distance = float(PointDistances(space, ears).one_sided_distance(torch.from_numpy(r.c)))
            opt[name] = {
                "iterations": r.iterations,
                "evaluations": r.evaluations,
                "success": r.success,
                "smooth_ratio": float(q.volume(torch.from_numpy(r.c)) / v0),
                "meshed_ratio": meshed / vol0,
                "meshed_error_of_target": meshed / (1.1 * vol0) - 1,
                "within_bounds": r.within_bounds,
                "constraint_residual": r.constraint_residual,
                "ear_points_distance": ear_distance,
                "seconds": r.seconds,
                "c": r.c.tolist(),
            }
            print("opt", name, opt[name]["meshed_ratio"], r.iterations, flush=True)
        results["optimization"] = opt
    Path(args.out).write_text(json.dumps(results, indent=1))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
