"""Benchmark: re-meshing a last-layer edit with the narrow-band feature cache vs dense re-evaluation.

    python bench/remesh_narrow_band.py [--resolutions 128 256] [--repeats 5] [--threads 2]

For the bundled bunny model, build a NarrowBandMesher (coarse corners + the band's features, once),
then for a sequence of mode-slider edits theta_i = theta + a_i v_1 / rms_1 (the editor's sliders)
time, side by side in one run:

- band: ``NarrowBandMesher.mesh(theta_i)``: band mat-vec + marching cubes (warm cache);
- band + basis: the same with ``set_basis([theta, v_1])``, the editor's path (sliders stay in a
  small span, so the band mat-vec has 2 columns instead of D + 1);
- dense: the network evaluated on the whole R^3 grid with the edited last layer, then marching cubes
  (what ``extract_mesh`` does for an edited checkpoint).

Reports medians, the ratio, and the Chamfer and Hausdorff distances between the two meshes of each edit.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

import numpy as np
import torch

from genie_inr.checkpoint import bundled_bunny_checkpoint, load_checkpoint
from genie_inr.edit import EditSession, edited_copy
from genie_inr.mesh import NarrowBandMesher, extract_mesh
from genie_inr.metrics import surface_distances
from genie_inr.model import head_parameters


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--resolutions", type=int, nargs="+", default=[128, 256])
    parser.add_argument("--repeats", type=int, default=5, help="slider edits timed per resolution")
    parser.add_argument("--dense-repeats", type=int, default=2, help="dense re-evaluations per resolution")
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    print(f"machine: {platform.machine()}, {torch.get_num_threads()} torch threads, torch {torch.__version__}")
    model = load_checkpoint(bundled_bunny_checkpoint()).model
    X = np.random.default_rng(0).uniform(-1, 1, size=(20_000, 3))
    session = EditSession(model, X)
    theta = head_parameters(model, 0)
    direction = session.modes.vectors[:, 1] / session.modes.mode_rms(1)
    amplitudes = np.linspace(-0.004, 0.004, args.repeats)
    for R in args.resolutions:
        t0 = time.perf_counter()
        mesher = NarrowBandMesher(model, R)
        mesher.mesh(theta)
        for a in (amplitudes[0], amplitudes[-1]):  # warm the band over the slider's range
            mesher.mesh(theta + a * direction)
        cold = time.perf_counter() - t0
        band_s, network_s, meshes = [], [], []
        for a in amplitudes:
            t = time.perf_counter()
            V, F = mesher.mesh(theta + a * direction)
            band_s.append(time.perf_counter() - t)
            assert mesher.last_stats is not None
            network_s.append(mesher.last_stats.seconds_network)
            meshes.append((V, F))
        mesher.set_basis(np.stack([theta, direction], axis=1))
        basis_s = []
        for a in amplitudes:
            t = time.perf_counter()
            Vb, Fb = mesher.mesh(theta + a * direction)
            basis_s.append(time.perf_counter() - t)
        basis_cd = surface_distances(Vb, Fb, *meshes[-1], n=100_000, seed=0).chamfer
        dense_s, cds, hds = [], [], []
        for i in np.linspace(0, len(amplitudes) - 1, args.dense_repeats).round().astype(int):
            edited = edited_copy(model, 0, amplitudes[i] * direction)
            t = time.perf_counter()
            Vd, Fd = extract_mesh(edited, R)
            dense_s.append(time.perf_counter() - t)
            d = surface_distances(*meshes[i], Vd, Fd, n=100_000, seed=0)
            cds.append(d.chamfer)
            hds.append(d.hausdorff)
            assert len(Vd) == len(meshes[i][0]), (len(Vd), len(meshes[i][0]))
        band, dense = statistics.median(band_s), statistics.median(dense_s)
        basis = statistics.median(basis_s)
        print(
            f"{R}^3: band {1000 * band:.0f} ms (median of {len(band_s)}, network {1000 * max(network_s):.0f} ms max), "
            f"band + basis {1000 * basis:.0f} ms (CD to band {basis_cd:.1e}), "
            f"dense {1000 * dense:.0f} ms (median of {len(dense_s)}), {dense / band:.1f}x, {dense / basis:.1f}x; "
            f"CD band vs dense max {max(cds):.2e}, Hausdorff max {max(hds):.2e}; "
            f"cache {mesher.cache_bytes / 2**20:.0f} MiB ({mesher.last_stats.cached_blocks} blocks of "
            f"{mesher.num_blocks**3}), cold start {cold:.1f} s"
        )


if __name__ == "__main__":
    main()
