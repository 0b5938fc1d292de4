"""The README's headline picture: the extrapolated ear pull, recovered in one shot by the four-head bunny model.

    python scripts/headline_picture.py [--out docs/edit-ear-pull.png] [--json docs/edit-ear-pull.json]

The setting of ``genie-inr study external`` (quick scale, seed 0; docs/external-edits.md): a four-head SIREN
trained on steps 0, 1, 3 and 5 of the authored ear pull (a bi-scale grab Kelvinlet on the closed bunny), then one
closed-form solve from head 0 toward step 6, which no head was trained on and which pulls the ear further than
any of them. Three panels: head 0, the target, the edit; each labelled with its Chamfer and Hausdorff distances
to the target (point-to-surface, normalized frame). Minutes on 2 CPU cores (the fit).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from genie_inr.checkpoint import BUNNY_CAPTION
from genie_inr.edit import EditSession, shape_target
from genie_inr.mesh import grid_features
from genie_inr.metrics import surface_distances
from genie_inr.model import head_parameters
from genie_inr.render import render_meshes
from genie_inr.sampling import EDIT_SAMPLING, parse_distribution, sample_points
from genie_inr.shapes import make_shape
from genie_inr.studies.ear_sequences import ear_pull_sequence
from genie_inr.training import fit_sdf, resolve_fit_config

STEPS, TRAINED, TARGET = 7, (0, 1, 3, 5), 6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="docs/edit-ear-pull.png")
    parser.add_argument("--json", default="docs/edit-ear-pull.json")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    t0 = time.perf_counter()
    base = make_shape("bunny-closed")
    pull = ear_pull_sequence(base, STEPS)
    fit = fit_sdf(
        [pull[k] for k in TRAINED],
        resolve_fit_config("quick", overrides={"steps": 1500, "seed": args.seed}),
        progress=False,
    )
    model, target = fit.model, pull[TARGET]
    X = sample_points(base, parse_distribution(EDIT_SAMPLING), 100_000, args.seed)
    session = EditSession(model, X)
    edit = session.solve(shape_target(target, X, session.head_output(0)), head=0)
    grid = grid_features(model, 128)
    theta = head_parameters(model, 0)
    head0, edited = grid.mesh(theta), grid.mesh(theta + edit.delta)
    d0 = surface_distances(target.V, target.F, *head0, n=100_000, seed=args.seed)
    d1 = surface_distances(target.V, target.F, *edited, n=100_000, seed=args.seed)
    eta = edit.diagnostics.eta
    render_meshes(
        [head0, (target.V, target.F), edited],
        args.out,
        titles=[
            f"head 0 (the scan): CD {d0.chamfer:.4f}, HD {d0.hausdorff:.3f}",
            "target: ear pulled further than any head",
            f"one solve: CD {d1.chamfer:.4f}, HD {d1.hausdorff:.3f}",
        ],
        caption=(
            "A 4-head SIREN trained on steps 0, 1, 3, 5 of an ear pull, edited\n"
            f"from head 0 toward step 6 in one linear solve (eta = {eta:.2f}).\n"
            f"CD, HD: point-to-surface, to the target.\n{BUNNY_CAPTION}"
        ),
        panel_size=500,
    )
    record = {
        "command": "python scripts/headline_picture.py",
        "trained_steps": list(TRAINED),
        "target_step": TARGET,
        "fit_seconds": fit.seconds,
        "final_loss": fit.final_loss,
        "eta": eta,
        "head0_to_target": {"chamfer": d0.chamfer, "hausdorff": d0.hausdorff},
        "edit_to_target": {"chamfer": d1.chamfer, "hausdorff": d1.hausdorff},
        "seconds_solve": edit.diagnostics.seconds_solve,
        "seconds_total": time.perf_counter() - t0,
    }
    Path(args.json).write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
    print(json.dumps(record, indent=2))
    print(f"wrote {args.out}, {args.json}")


if __name__ == "__main__":
    main()
