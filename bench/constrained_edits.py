"""Benchmark: drags with keep regions and volume on the bundled bunny; brush (displacement-field) vs mesh-target edits.

    python bench/constrained_edits.py --ear-models DIR [--out docs/constrained-edits/results.json]

Part 1, the bundled bunny in its normalized frame, N = 50,000 samples of
``0.5*band:0.05+0.5*volumetric`` around the model's own zero level set (128^3 marching cubes):
drag the topmost point of the ear (the highest vertex, Newton-projected) by 0.05 along +x, radius
0.15, without and with a keep region beyond 0.45 and with --keep-volume. Every number is measured
on 128^3 meshes of the edited field: the handle miss (distance from q to the edited mesh), the mean
and largest motion of base vertices farther than 0.45 from the handle (distance to the edited mesh),
the enclosed volumes. Then 50 warm drags with the keep region fixed and new handle targets, timed. ``--enriched-drag``
runs the same drags (untimed) on head 0 of the span-enriched ear-pull model, to see what its
extra heads buy in locality.

Part 2 (acceptance 3), the span-enriched ear-lift and ear-pull models of ``study compare``
(``genie_inr.studies.ear_edit_models``; DIR holds or receives ``ear-lift.safetensors`` and
``ear-pull.safetensors``), head 0 edited toward each of the three withheld targets, two ways:

- mesh target: y = sdf_target(X) - f_0(X), the target mesh's exact signed distance at the N samples;
- brush (linear): y = -grad f_0 . u with u the brush stroke that makes the target (ear pull: the grab
  at t = k/6, exactly the sequence's stroke; ear lift: the bend from the lowered pose by +30 k/4
  degrees, its ball weights evaluated at the lowered points, where the sequence evaluates them at
  the scan's);
- brush (transported): the same stroke, with the SDF carried along it (``order="transported"``);
- brush (pullback): the same stroke, y = f(phi^-1(x)) - f(x) with phi(x) = x + u(x) inverted by fixed-point
  iteration and one forward pass of head 0 at the pulled-back points (``order="pullback"``); the inverse
  map's convergence (largest residual, samples without an inverse) is recorded;
- brush (distance): the same stroke, the signed distance to the stroked surface (``order="distance"``): the
  pullback within half a point spacing of the surface, beyond it the distance to head 0's base-surface points
  (64^3) pushed through the stroke, with the pullback's sign, plus head 0's own departure from a distance where
  that exceeds a point spacing;
- ear lift only, brush (pullback, exact stroke): the sequence's own strokes, which the single bend above only
  approximates: head 0 is the scan lowered by the bend phi (-30 degrees), target k is the scan bent by psi_k
  (-30 (1 - k/4) degrees), so the map from head 0 to the target is psi_k o phi^-1 and its pullback is
  y = f_0(phi(psi_k^-1(x))) - f_0(x): :func:`pullback_target` with u = psi_k's stroke and f = f_0 o phi
  (min_move 0, since phi moves points that psi_k barely moves);
- ear lift only, brush (distance, exact stroke): the same map, as the distance target: the base-surface
  points carried by psi_k o phi^-1 (phi^-1 by :func:`inverse_points`).

CD/HD (point-to-surface, 100,000 samples, normalized frame) of each 128^3 mesh to the target mesh,
and the time of each route per edit (target construction plus solve; with ``--repeats R`` the median
of R runs, for every route alike; the routes alternate, each repeat running the mesh route and then
every brush route, and before each brush edit the weighted factorizations but the unit one are
dropped, so an edit that leaves samples out pays for its own), with the one-off costs of the brush
routes (the gradient pass; the base surface and the samples' distances to it) reported beside it;
every repeat's time is in the record (``seconds_all_repeats``), with the load average before and after,
and the process (CPU) time of each beside it (``cpu_seconds_all_repeats``, median ``cpu_seconds``), which
other jobs on a shared machine disturb far less.
``--orders`` picks the brush target orders (default all). For the distance target the largest change
from the unrestricted target (the pullback's forward pass at every moving sample) is recorded, untimed.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from dataclasses import replace
from pathlib import Path

import igl
import numpy as np
import torch

from genie_inr.checkpoint import bundled_bunny_checkpoint, load_checkpoint
from genie_inr.deform import Deformation
from genie_inr.edit import (
    TARGET_ORDERS,
    ConstrainedEditor,
    Drag,
    EditSession,
    PullbackTarget,
    brush_displacement,
    inverse_points,
    pullback_skip_move,
    pullback_target,
    stroked_distance_target,
    stroked_point_distances,
)
from genie_inr.edit.displacement import scattered_inverse, stroke_move_bound
from genie_inr.edit.stroked_distance import BAND_PER_SPACING, TOLERANCE_PER_SPACING
from genie_inr.edit.targets import UNMOVED
from genie_inr.mesh import NarrowBandMesher, enclosed_volume
from genie_inr.metrics import surface_distances
from genie_inr.model import head_parameters, newton_projection
from genie_inr.sampling import EDIT_SAMPLING, parse_distribution, sample_points
from genie_inr.shapes import Shape, make_shape
from genie_inr.studies import ear_edit_models
from genie_inr.studies.ear_sequences import EAR_LIFT, EAR_PULL


def _distance_to_mesh(P, V, F):
    sq, _, _ = igl.point_mesh_squared_distance(np.ascontiguousarray(P, dtype=np.float64), V, F)
    return np.sqrt(np.maximum(np.asarray(sq), 0.0))


def bunny_drags(model: torch.nn.Module, resolution: int, n: int, warm: int) -> dict[str, object]:
    theta = head_parameters(model, 0)
    mesher = NarrowBandMesher(model, resolution)
    V0, F0 = mesher.mesh(theta)
    volume0 = enclosed_volume(V0, F0)
    top = V0[np.argmax(V0[:, 1])]
    projected, _, _ = newton_projection(model, top[None])
    p = projected[0]
    q = p + np.array([0.05, 0.0, 0.0])
    X = sample_points(Shape("head 0", V0, F0), parse_distribution(EDIT_SAMPLING), n, 0)
    t0 = time.perf_counter()
    session = EditSession(model, X)
    seconds_session = time.perf_counter() - t0
    editor = ConstrainedEditor(session)
    far = np.linalg.norm(V0 - p, axis=1) > 0.45
    cases = {
        "drag": {},
        "drag + keep-beyond 0.45": {"keep_beyond": 0.45},
        "drag + keep-volume": {"keep_volume": True},
        "drag + keep-beyond 0.45 + keep-volume": {"keep_beyond": 0.45, "keep_volume": True},
    }
    rows = []
    for name, kwargs in cases.items():
        t = time.perf_counter()
        result = editor.drag([Drag(tuple(p), tuple(q))], 0.15, far_distance=0.45, **kwargs)
        seconds_call = time.perf_counter() - t
        V1, F1 = mesher.mesh(theta + result.delta)
        motion = _distance_to_mesh(V0[far], V1, F1)
        volume = enclosed_volume(V1, F1)
        rows.append(
            {
                "case": name,
                "handle_miss_mesh": float(_distance_to_mesh(q[None], V1, F1)[0]),
                "far_mean_motion_mesh": float(motion.mean()),
                "far_max_motion_mesh": float(motion.max()),
                "volume_change_mesh": volume - volume0,
                "volume_change_relative": (volume - volume0) / volume0,
                "seconds_first_call": seconds_call,
                **result.to_dict(),
            }
        )
        print(
            f"{name:40s} miss {rows[-1]['handle_miss_mesh']:.2e}  far mean {motion.mean():.4f} max {motion.max():.4f}"
            f"  dV {volume - volume0:+.3e} ({(volume - volume0) / volume0:+.3%})  first call {seconds_call:.2f} s",
            flush=True,
        )
    solve, total = [], []
    for k in range(warm):  # no warm drags when warm = 0
        target = q + np.array([0.0, 0.001 * (k + 1), 0.0])
        t = time.perf_counter()
        result = editor.drag([Drag(tuple(p), tuple(target))], 0.15, keep_beyond=0.45, far_distance=0.45)
        total.append(time.perf_counter() - t)
        solve.append(result.diagnostics.seconds_solve + result.seconds_target)
    warm_record = None
    if warm:
        warm_record = {
            "drags": warm,
            "median_seconds_target_and_solve": statistics.median(solve),
            "median_seconds_call_with_diagnostics": statistics.median(total),
        }
        print(
            f"warm drag (keep region fixed, new target), N = {n}: target + solve "
            f"{statistics.median(solve) * 1e3:.2f} ms, whole call with diagnostics "
            f"{statistics.median(total) * 1e3:.2f} ms (medians of {warm})",
            flush=True,
        )
    return {
        "handle": p.tolist(),
        "handle_projection_distance": float(np.linalg.norm(p - top)),
        "target": q.tolist(),
        "volume_base_mesh": volume0,
        "far_base_vertices": int(far.sum()),
        "seconds_session": seconds_session,
        "seconds_gradients": editor.seconds_gradients,
        "seconds_base_surface": editor.surface.seconds,
        "cases": rows,
        "warm": warm_record,
    }


def unrestricted_distance(editor: ConstrainedEditor, brush: Deformation) -> np.ndarray:
    """Return the distance target with the pullback's forward pass at every moving sample (no settled level)."""
    X, f = editor.session.X, editor.session.head_output(editor.head)
    target = pullback_target(X, f, lambda P: brush_displacement(brush, P), editor.head_sdf)
    base = editor.surface_distances
    d, _ = stroked_point_distances(base, X, base.points + brush_displacement(brush, base.points))
    band, tolerance = BAND_PER_SPACING * base.spacing, TOLERANCE_PER_SPACING * base.spacing
    return stroked_distance_target(f, f + target.y, d, base.distances, band, tolerance, target.inverse.converged)


def ear_brushes(
    folder: Path,
    resolution: int,
    n: int,
    metric_samples: int,
    orders: tuple[str, ...] = TARGET_ORDERS,
    repeats: int = 1,
    only: str | None = None,
) -> list[dict[str, object]]:
    base = make_shape("bunny-closed")
    models = ear_edit_models(base, folder, progress=False)
    rows = []
    for m in models:
        if only is not None and m.name != only:
            continue
        model = m.checkpoint.model
        theta = head_parameters(model, 0)
        X = sample_points(base, parse_distribution(EDIT_SAMPLING), n, 0)
        session = EditSession(model, X)
        editor = ConstrainedEditor(session)
        _ = editor.gradients  # the one-off gradient pass of the brush route
        _ = editor.surface_distances  # and the distance target's: the base surface and the samples' distances
        t = time.perf_counter()
        scan = scan_points(editor) if m.name == "ear lift" else None  # the exact stroke's, in the scan's pose
        seconds_scan = time.perf_counter() - t
        mesher = NarrowBandMesher(model, resolution)
        f0 = session.head_output(0)
        for k, target in enumerate(m.targets):
            if m.name == "ear lift":
                step = k + 1  # lift[1..3]; head 0 is lift[0] (ears lowered by 30 degrees)
                brush = Deformation(
                    "bend",
                    center=EAR_LIFT.center,
                    radius=EAR_LIFT.radius,
                    angle_degrees=-EAR_LIFT.angle_degrees * step / 4,
                    axis=EAR_LIFT.axis,
                    hinge=EAR_LIFT.hinge,
                    falloff=EAR_LIFT.falloff,
                )
            else:
                step = (2, 4, 6)[k]
                assert EAR_PULL.move is not None
                brush = Deformation(
                    "grab",
                    center=EAR_PULL.center,
                    radius=EAR_PULL.radius,
                    move=tuple(float(c) * step / 6 for c in EAR_PULL.move),
                    poisson_ratio=EAR_PULL.poisson_ratio,
                    biscale=EAR_PULL.biscale,
                )
            # The routes side by side, alternating: each repeat runs the mesh route, then every brush route.
            # Before each brush edit the weighted factorizations other than the unit one (paid once per
            # session) are dropped, so an edit that leaves samples out (a fold) pays for its own, as a new
            # stroke would; the repeats of one stroke do not reuse it.
            load_mesh = os.getloadavg()[0]
            mesh_times: list[float] = []
            brush_times: dict[str, list[float]] = {order: [] for order in orders}
            cpu: dict[str, list[float]] = {"mesh target": [], **{f"brush ({o})": [] for o in orders}}
            brush_results = {}
            runs = []
            for _ in range(repeats):
                t, c = time.perf_counter(), time.process_time()
                y_mesh = target.signed_distance(X) - f0
                mesh_result = session.solve(y_mesh, head=0)
                mesh_times.append(time.perf_counter() - t)
                cpu["mesh target"].append(time.process_time() - c)
                for order in orders:
                    fresh_factorizations(editor)
                    t, c = time.perf_counter(), time.process_time()
                    brush_results[order] = editor.brush(brush, order=order)
                    brush_times[order].append(time.perf_counter() - t)
                    cpu[f"brush ({order})"].append(time.process_time() - c)
                if m.name == "ear lift":
                    fresh_factorizations(editor)
                    assert scan is not None
                    runs.append(exact_lift_routes(editor, f0, step, scan))
            load_end = os.getloadavg()[0]
            seconds_mesh = statistics.median(mesh_times)
            routes = [("mesh target", mesh_result.delta, seconds_mesh, mesh_result.diagnostics.eta, None)]
            for order in orders:
                brush_result = brush_results[order]
                inverse = brush_result.to_dict()["inverse"]
                if order == "distance":  # untimed: the restricted target against the unrestricted one
                    change = float(
                        np.abs(editor.brush_target(brush, order=order) - unrestricted_distance(editor, brush)).max()
                    )
                    inverse = {**inverse, "max_abs_change_from_unrestricted_target": change}
                seconds = statistics.median(brush_times[order])
                routes.append((f"brush ({order})", brush_result.delta, seconds, brush_result.diagnostics.eta, inverse))
            if runs:
                for i, entry in enumerate(runs[-1]):  # the last run's results, the median time of all
                    routes.append((*entry[:2], statistics.median(r[i][2] for r in runs), *entry[3:5]))
            record = {"model": m.name, "target": target.name, "step": step, "brush": brush.to_dict()}
            record["load_before_routes"] = load_mesh
            record["load_after_routes"] = load_end
            all_times = {"mesh target": mesh_times, **{f"brush ({o})": v for o, v in brush_times.items()}}
            if runs:
                all_times.update({entry[0]: [r[i][2] for r in runs] for i, entry in enumerate(runs[-1])})
                cpu.update({entry[0]: [r[i][5] for r in runs] for i, entry in enumerate(runs[-1])})
            record["seconds_all_repeats"] = all_times
            record["cpu_seconds_all_repeats"] = cpu  # process time: what each route itself used of a core
            for route, delta, seconds, eta, inverse in routes:
                V, F = mesher.mesh(theta + delta)
                d = surface_distances(target.V, target.F, V, F, n=metric_samples, seed=0)
                record[route] = {"chamfer": d.chamfer, "hausdorff": d.hausdorff, "seconds": seconds, "eta": eta}
                record[route]["cpu_seconds"] = statistics.median(cpu[route])
                if inverse is not None:
                    record[route]["inverse"] = inverse
            record["seconds_gradients_once"] = editor.seconds_gradients
            record["seconds_surface_distances_once"] = editor.surface.seconds + editor.surface_distances.seconds
            record["seconds_base_surface_once"] = editor.surface.seconds
            record["seconds_sample_distances_once"] = editor.surface_distances.seconds
            if m.name == "ear lift":
                record["seconds_scan_points_once"] = seconds_scan
            rows.append(record)
            line = " | ".join(
                f"{route} CD {record[route]['chamfer']:.4f} HD {record[route]['hausdorff']:.4f} "
                f"{record[route]['seconds']:.3f} s"
                for route, *_ in routes
            )
            once = f"{editor.seconds_gradients:.2f} s gradients, {record['seconds_surface_distances_once']:.2f} s"
            once += " base surface and distances"
            print(f"{target.name:20s} {line} (+ {once} once)", flush=True)
    return rows


def fresh_factorizations(editor: ConstrainedEditor) -> None:
    """Drop the editor's cached weighted factorizations but the unit one, which a session builds once (untimed)."""
    editor.cache.clear()
    editor.cache.get(np.ones(editor.session.num_points))


def scan_points(editor: ConstrainedEditor) -> np.ndarray:
    """Return head 0's base-surface points carried back to the scan's pose, phi^-1(S) (once per model, untimed)."""
    return inverse_points(editor.surface_distances.points, lambda P: EAR_LIFT.deformed_vertices(P, 1.0) - P).points


def exact_lift_routes(editor: ConstrainedEditor, f0: np.ndarray, step: int, scan: np.ndarray) -> list[tuple]:
    """Return the route records of the ear lift's exact map psi o phi^-1 as a pullback and as a distance target.

    The pullback is f_0(phi(psi^-1(x))) - f_0(x); the distance target uses it near the surface and the distance
    to head 0's base-surface points carried by psi o phi^-1 off it. Each is timed end to end (the distance
    route builds its own pullback of f_0 through the composite map, its forward pass restricted as the
    editor's; the largest change of its target from the unrestricted one is recorded, untimed).
    """
    t, c = time.perf_counter(), time.process_time()
    to_target = replace(EAR_LIFT, angle_degrees=EAR_LIFT.angle_degrees * (1 - step / 4))  # scan -> target

    def lowered_head(P: np.ndarray) -> np.ndarray:
        return editor.head_sdf(EAR_LIFT.deformed_vertices(P, 1.0))  # f_0 o phi: phi takes the scan to head 0

    def stroke(P: np.ndarray) -> np.ndarray:
        return brush_displacement(to_target, P)

    X = editor.session.X
    bound = stroke_move_bound(to_target, X)  # the bend's region holds still beyond its reach: no inverse there
    target = pullback_target(X, f0, stroke, lowered_head, min_move=0.0, move_bound=bound)
    weights = None if target.inverse.unconverged == 0 else np.where(target.inverse.converged, 1.0, 0.0)
    result = editor.solve(target.y, weights, whole_target=True)
    seconds, cpu = time.perf_counter() - t, time.process_time() - c
    inverse = {"unconverged_samples": target.inverse.unconverged, "newton_points": target.inverse.newton_points}
    inverse["max_residual_converged"] = target.inverse.max_residual
    routes = [("brush (pullback, exact stroke)", result.delta, seconds, result.diagnostics.eta, inverse, cpu)]

    def pull_back(level: float) -> PullbackTarget:
        # F = f_0(w), w = phi(psi^-1(x)), is needed only where |F| < level, and beyond only its side: with
        # |grad f_0| <= ASSUMED_LIPSCHITZ, a sample with |f_0(x)| - L |w - x| >= level keeps F = f_0(x) (as the
        # editor's route, with the composite map's w in place of phi^-1(x)); w only where psi^-1 moves the sample
        moves = stroke_move_bound(to_target, X) > 0.0
        inverse_map = scattered_inverse(inverse_points(X[moves], stroke), moves, X)  # psi^-1
        size = np.linalg.norm(inverse_map.points - X, axis=1)
        moving = np.flatnonzero((size > UNMOVED * size.max()) & inverse_map.converged)  # pullback_target's, min_move 0
        w = EAR_LIFT.deformed_vertices(inverse_map.points[moving], 1.0)
        near = np.linalg.norm(w - X[moving], axis=1) > pullback_skip_move(f0[moving], 0.0, level)
        y = np.zeros(len(X))
        y[moving[near]] = editor.head_sdf(w[near]) - f0[moving[near]]
        return PullbackTarget(y, inverse_map, int(near.sum()))

    t, c = time.perf_counter(), time.process_time()
    stroked = to_target.deformed_vertices(scan, 1.0)
    y, distance_pullback, _ = editor.distance_target(stroked, pull_back)
    seconds, cpu = time.perf_counter() - t, time.process_time() - c
    base = editor.surface_distances
    band, tolerance = BAND_PER_SPACING * base.spacing, TOLERANCE_PER_SPACING * base.spacing
    d, _ = stroked_point_distances(base, X, stroked)
    unrestricted = stroked_distance_target(  # untimed: the same target from the full pullback
        f0, f0 + target.y, d, base.distances, band, tolerance, target.inverse.converged
    )
    inverse_map = distance_pullback.inverse
    weights = None if inverse_map.unconverged == 0 else np.where(inverse_map.converged, 1.0, 0.0)
    t, c = time.perf_counter(), time.process_time()
    result = editor.solve(y, weights, whole_target=True)
    seconds, cpu = seconds + time.perf_counter() - t, cpu + time.process_time() - c
    inverse = {**inverse, "max_abs_change_from_unrestricted_target": float(np.abs(y - unrestricted).max())}
    routes.append(("brush (distance, exact stroke)", result.delta, seconds, result.diagnostics.eta, inverse, cpu))
    return routes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ear-models", type=Path, required=True, help="folder of the ear-lift and ear-pull models")
    parser.add_argument("--out", type=Path, default=Path("docs/constrained-edits/results.json"))
    parser.add_argument("--resolution", type=int, default=128)
    parser.add_argument("--n", type=int, default=50_000, help="samples of the bunny drags")
    parser.add_argument("--ear-n", type=int, default=100_000, help="samples of the ear edits (the study's)")
    parser.add_argument("--warm", type=int, default=50)
    parser.add_argument("--metric-samples", type=int, default=100_000)
    parser.add_argument("--skip-ears", action="store_true")
    parser.add_argument("--skip-bunny", action="store_true")
    parser.add_argument(
        "--repeats", type=int, default=1, help="time the mesh route and each brush route this often (median)"
    )
    parser.add_argument(
        "--orders",
        default=",".join(TARGET_ORDERS),
        help=f"brush target orders to run beside the mesh target, comma-separated (default {','.join(TARGET_ORDERS)})",
    )
    parser.add_argument(
        "--enriched-drag", action="store_true", help="also drag head 0 of the span-enriched ear-pull model"
    )
    parser.add_argument("--only", choices=("ear lift", "ear pull"), help="run the brush comparison on one model only")
    args = parser.parse_args()
    load = os.getloadavg()
    machine = (
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, torch {torch.__version__}, "
        f"threads {torch.get_num_threads()}, load average at start {load[0]:.1f}"
    )
    print(machine, flush=True)
    record: dict[str, object] = {
        "machine": machine,
        "command": "python bench/constrained_edits.py "
        + " ".join(f"--{k.replace('_', '-')} {v}" for k, v in vars(args).items() if k not in ("skip_ears",)),
    }
    if not args.skip_bunny:
        print("the bundled bunny (one head):", flush=True)
        bunny = load_checkpoint(bundled_bunny_checkpoint()).model
        record["bunny"] = bunny_drags(bunny, args.resolution, args.n, args.warm)
    if args.enriched_drag:
        print("the span-enriched ear-pull model, head 0 (the scan):", flush=True)
        models = ear_edit_models(make_shape("bunny-closed"), args.ear_models, progress=False)
        record["enriched_drag"] = bunny_drags(models[1].checkpoint.model, args.resolution, args.n, 0)
    if not args.skip_ears:
        orders = tuple(o.strip() for o in args.orders.split(","))
        unknown = [o for o in orders if o not in TARGET_ORDERS]
        if unknown:
            parser.error(f"unknown --orders {unknown}: use {', '.join(TARGET_ORDERS)}")
        record["ears"] = ear_brushes(
            args.ear_models, args.resolution, args.ear_n, args.metric_samples, orders, args.repeats, args.only
        )
    record["load_average_at_end"] = os.getloadavg()[0]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(record, indent=2, default=float))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
