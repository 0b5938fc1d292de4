"""The three examples of docs/design-space.md, run as written there, with their figures printed.

PYTHONPATH=src python bench/design_space_examples.py
"""

# --- docs example: start ---
import numpy as np
import torch
import trimesh

import genie_inr as gi
from genie_inr.demo import bundled_bunny_checkpoint

ckpt = gi.load_checkpoint(bundled_bunny_checkpoint())
space = gi.DesignSpace(ckpt, k=20, n=100_000)  # f(x; c) = f0(x) + [h(x); 1]^T V_20 S c, c in SDF units
geometry = gi.LevelSetIntegrals(space.field_basis, resolution=96, reach=0.1)
zero = torch.zeros(space.k, dtype=torch.float64)
v0, x0 = geometry.volume(zero).detach(), geometry.centroid(zero).detach()

# 1. Grow the volume by 10% while the tips of the ears stay where they are (exact linear constraints).
V0, F0 = space.mesh(np.zeros(space.k))
tips = V0[V0[:, 1] > V0[:, 1].max() - 0.1]
ears = tips[np.random.default_rng(0).choice(len(tips), 8, replace=False)]
grow = gi.optimize(
    space,
    lambda c: (geometry.volume(c) / v0 - 1.1) ** 2,
    constraints=[gi.CoefficientConstraint.fixed_points(space, ears)],
    bounds=None,
)

# 2. Move the centroid by 0.02 along +x at constant volume (a nonlinear equality: slsqp).
goal = x0 + torch.tensor([0.02, 0.0, 0.0], dtype=torch.float64)
move = gi.optimize(
    space,
    lambda c: ((geometry.centroid(c) - goal) ** 2).sum() + 1e-4 * (c**2).sum(),
    constraints=[lambda c: (geometry.volume(c) / v0 - 1.0).reshape(1)],
    method="slsqp",
    bounds=None,
)

# 3. Fit a partial, noisy scan with outliers: a robust loss of the distances from the scan to the surface.
V, F = space.mesh(np.zeros(space.k))
stretched = V.mean(axis=0) + (V - V.mean(axis=0)) * [1.10, 0.92, 1.0]
rng = np.random.default_rng(2)
P, _ = trimesh.sample.sample_surface(trimesh.Trimesh(stretched, F), 20_000, seed=2)
P = P[P[:, 2] > np.median(P[:, 2])] + rng.normal(0.0, 0.018, size=(10_000, 3))
scan = np.concatenate([P, rng.uniform(-1, 1, size=(500, 3))])
distances = gi.PointDistances(space, scan)
fit = gi.optimize(
    space,
    lambda c: (
        torch.nn.functional.huber_loss(distances.signed_distance(c), torch.zeros(len(scan)).double(), delta=0.02)
        + 1e-2 * (c**2).sum()
    ),
    bounds=None,
)
# --- docs example: end ---

if __name__ == "__main__":
    for name, r in (("grow", grow), ("move", move), ("fit", fit)):
        Vr, Fr = space.mesh(r.c)
        mesh = trimesh.Trimesh(Vr, Fr)
        print(
            f"{name}: {r.iterations} iterations, {r.evaluations} evaluations, {r.seconds:.2f} s, success {r.success}; "
            f"meshed volume ratio {mesh.volume / trimesh.Trimesh(V0, F0).volume:.5f}, "
            f"meshed centroid shift {np.round(mesh.center_mass - trimesh.Trimesh(V0, F0).center_mass, 4).tolist()}, "
            f"constraint residual {r.constraint_residual:.2e}"
        )
    ear_distance = float(gi.PointDistances(space, ears).one_sided_distance(torch.from_numpy(grow.c)))
    print(f"grow: mean distance of the 8 ear points to the grown surface {ear_distance:.2e}")
    d = gi.metrics.surface_distances(*space.mesh(fit.c), stretched, F)
    d0 = gi.metrics.surface_distances(V, F, stretched, F)
    print(f"fit: CD to the stretched bunny {d.chamfer:.4f} (the model itself: {d0.chamfer:.4f})")
