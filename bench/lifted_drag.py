"""Benchmark: the lifted ear drag on the bundled bunny, local and full solves, against the plain drag.

    OPENBLAS_NUM_THREADS=1 python bench/lifted_drag.py [--cells 4] [--n 50000] [--out docs/lifted-edits/drag.json]

The bundled bunny in its normalized frame; N samples of the edit mixture (``EDIT_SAMPLING``, seed 0)
around the model's own zero level set (128^3 marching cubes); the handle is the topmost vertex of that
mesh, Newton-projected, dragged by 0.05 along +x with radius 0.15; the far surface is the base mesh's
vertices farther than 0.45 from the handle (the keep-beyond distance of the issue's acceptance).

Cases: the plain drag (:class:`~genie_inr.edit.ConstrainedEditor`, with its keep region beyond 0.45 and
without), and the lifted drag (:class:`~genie_inr.lift.LiftedDragEditor`, m = ``--cells``, degree 2), local
and full, with the keep region's weights (the default, 100 beyond 0.45) and without, each without and with
``keep_volume``. Each edit is meshed at 128^3 and measured on the mesh:
the handle miss (distance from q to the edited mesh), the far vertices' motion (distance to the edited mesh,
mean and max), the enclosed volume's change. Lifted meshes come from
:func:`~genie_inr.mesh.grid_features` of the lifted model (its base features and partition values).

Costs (one thread: the script sets torch's threads to 1, and OPENBLAS_NUM_THREADS=1 must be set by the caller):
lifted features, the Gram G', lambda_max of G' (the ridge's reference), each case's first drag and its
factorizations (the local block, the keep region's weighted block, the whole G'); then ``--warm`` drags with new
targets q (the same handle) for each solve, with the keep weights and the volume constraint: the median of
target + constraint rows + solve (no mesh, no diagnostics). The load average is recorded before and after,
with the machine.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from pathlib import Path

import igl
import numpy as np
import torch

from genie_inr.checkpoint import bundled_bunny_checkpoint, load_checkpoint
from genie_inr.edit import DEFAULT_KEEP_WEIGHT, ConstrainedEditor, Drag, EditSession
from genie_inr.lift import LiftedDragEditor, LiftedEditSession, lift
from genie_inr.mesh import enclosed_volume, grid_features
from genie_inr.model import head_parameters, newton_projection
from genie_inr.sampling import EDIT_SAMPLING, parse_distribution, sample_points
from genie_inr.shapes import Shape


def distance_to_mesh(P: np.ndarray, V: np.ndarray, F: np.ndarray) -> np.ndarray:
    sq, _, _ = igl.point_mesh_squared_distance(np.ascontiguousarray(P, dtype=np.float64), V, F)
    return np.sqrt(np.maximum(np.asarray(sq), 0.0))


def mesh_measures(V1, F1, V0, far, q, volume0) -> dict[str, float]:
    motion = distance_to_mesh(V0[far], V1, F1)
    volume = enclosed_volume(V1, F1)
    return {
        "handle_miss_mesh": float(distance_to_mesh(q[None], V1, F1)[0]),
        "far_mean_motion_mesh": float(motion.mean()),
        "far_max_motion_mesh": float(motion.max()),
        "volume_change_relative": (volume - volume0) / volume0,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=4)
    parser.add_argument("--degree", type=int, default=2)
    parser.add_argument("--n", type=int, default=50_000)
    parser.add_argument("--resolution", type=int, default=128)
    parser.add_argument("--warm", type=int, default=20)
    parser.add_argument("--margin", type=float, default=0.0)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    torch.set_num_threads(1)
    record: dict[str, object] = {
        "command": "OPENBLAS_NUM_THREADS=1 python bench/lifted_drag.py "
        f"--cells {args.cells} --degree {args.degree} --n {args.n} --warm {args.warm} --margin {args.margin}",
        "machine": {"platform": platform.platform(), "processor": platform.processor(), "cpus": os.cpu_count()},
        "openblas_threads": os.environ.get("OPENBLAS_NUM_THREADS"),
        "load_before": os.getloadavg(),
    }
    model = load_checkpoint(bundled_bunny_checkpoint()).model
    theta = head_parameters(model, 0)
    t = time.perf_counter()
    grid = grid_features(model, args.resolution)
    seconds_grid_plain = time.perf_counter() - t
    t = time.perf_counter()
    V0, F0 = grid.mesh(theta)
    seconds_mesh_plain = time.perf_counter() - t
    volume0 = enclosed_volume(V0, F0)
    top = V0[np.argmax(V0[:, 1])]
    p = newton_projection(model, top[None])[0][0]
    q = p + np.array([0.05, 0.0, 0.0])
    far = np.linalg.norm(V0 - p, axis=1) > 0.45
    X = sample_points(Shape("head 0", V0, F0), parse_distribution(EDIT_SAMPLING), args.n, 0)
    drag = Drag(tuple(p), tuple(q))
    rows = []

    session = EditSession(model, X)
    editor = ConstrainedEditor(session)
    for name, kwargs in {"plain, keep-beyond 0.45": {"keep_beyond": 0.45}, "plain, no keep weights": {}}.items():
        result = editor.drag([drag], 0.15, far_distance=0.45, **kwargs)
        V1, F1 = grid.mesh(theta + result.delta)
        rows.append({"case": name, **mesh_measures(V1, F1, V0, far, q, volume0), **result.to_dict()})
        print(name, {k: v for k, v in rows[-1].items() if k.endswith(("mesh", "relative"))}, flush=True)
    del grid, session, editor

    lifted = lift(model, args.cells, args.degree)
    t = time.perf_counter()
    lifted_grid = grid_features(lifted, args.resolution)
    seconds_grid_lifted = time.perf_counter() - t
    theta_lifted = head_parameters(lifted, 0)  # with the lifted layer's own bias, as the grid takes it
    t = time.perf_counter()
    VL, FL = lifted_grid.mesh(theta_lifted)
    seconds_mesh_lifted = time.perf_counter() - t
    record["mesh"] = {
        "resolution": args.resolution,
        "seconds_grid_features_plain": seconds_grid_plain,
        "seconds_grid_features_lifted": seconds_grid_lifted,
        "seconds_field_and_marching_cubes_plain": seconds_mesh_plain,
        "seconds_field_and_marching_cubes_lifted": seconds_mesh_lifted,
        "lifted_mesh_equals_plain": bool(VL.shape == V0.shape and np.abs(VL - V0).max() < 1e-4),
        "max_vertex_difference": float(np.abs(VL - V0).max()) if VL.shape == V0.shape else None,
    }
    print(record["mesh"], flush=True)

    t, c = time.perf_counter(), time.process_time()
    lsession = LiftedEditSession(lifted, X)
    seconds_session, cpu_session = time.perf_counter() - t, time.process_time() - c
    c = time.process_time()
    _ = lsession.ridge_reference
    cpu_reference = time.process_time() - c
    ldrag = LiftedDragEditor(lsession)
    _ = ldrag.gradients
    _ = ldrag.surface
    costs: dict[str, float] = {
        "seconds_features": lsession.seconds_features,
        "seconds_gram": lsession.seconds_gram,
        "seconds_session": seconds_session,
        "cpu_seconds_session": cpu_session,
        "cpu_seconds_lambda_max": cpu_reference,
        "seconds_gradients": ldrag.seconds_gradients,
        "seconds_base_surface": ldrag.surface.seconds,
    }
    for solve in ("local", "full"):
        for weights in (True, False):
            for keep_volume in (False, True):
                name = f"lifted m={args.cells} {solve}" + (", keep weights" if weights else ", no keep weights")
                name += ", keep-volume" if keep_volume else ""
                t, c = time.perf_counter(), time.process_time()
                result = ldrag.drag(
                    [drag],
                    0.15,
                    keep_beyond=0.45,
                    keep_weight=DEFAULT_KEEP_WEIGHT if weights else None,
                    keep_volume=keep_volume,
                    solve=solve,
                    margin=args.margin,
                )
                seconds_call, cpu_call = time.perf_counter() - t, time.process_time() - c
                if not keep_volume:
                    costs[f"seconds_first_drag: {name}"] = seconds_call
                    costs[f"cpu_seconds_first_drag: {name}"] = cpu_call
                    costs[f"seconds_factorization: {name}"] = result.diagnostics.seconds_factorization
                V1, F1 = lifted_grid.mesh(np.r_[head_parameters(lifted, 0, False) + result.delta, 0.0])
                rows.append({"case": name, **mesh_measures(V1, F1, V0, far, q, volume0), **result.to_dict()})
                rows[-1]["free_function_count"] = len(rows[-1].pop("free_functions"))
                print(
                    name, {k: v for k, v in rows[-1].items() if k.endswith(("mesh", "relative", "count"))}, flush=True
                )
    costs["seconds_lambda_max"] = lsession.seconds_reference
    costs["seconds_whole_factorization"] = lsession.seconds_factorization

    warm: dict[str, object] = {}
    for solve in ("local", "full"):
        times, cpu = [], []
        for k in range(args.warm):
            target = q + np.array([0.0, 0.001 * (k + 1), 0.0])
            c = time.process_time()
            result = ldrag.drag(  # this handle's keep weights and volume row, as the first drags: no factorization
                [Drag(tuple(p), tuple(target))],
                0.15,
                keep_beyond=0.45,
                keep_volume=True,
                solve=solve,
                margin=args.margin,
            )
            cpu.append(time.process_time() - c)
            times.append(result.seconds_target + result.diagnostics.seconds_solve)
        warm[solve] = {
            "drags": args.warm,
            "median_seconds_target_rows_and_solve": statistics.median(times),
            "min_seconds_target_rows_and_solve": min(times),
            "median_cpu_seconds_whole_call": statistics.median(cpu),
        }
        print(solve, "warm", warm[solve], flush=True)
    record.update(
        {
            "handle": p.tolist(),
            "target": q.tolist(),
            "far_base_vertices": int(far.sum()),
            "costs": costs,
            "local_factorizations": lsession.local_factorizations,
            "cases": rows,
            "warm": warm,
            "load_after": os.getloadavg(),
        }
    )
    print(json.dumps({"costs": costs, "warm": warm, "load": [record["load_before"], record["load_after"]]}, indent=1))
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(record, indent=1, default=float))


if __name__ == "__main__":
    main()
