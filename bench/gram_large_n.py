"""Benchmark: the chunked Gram at large N stays within memory; time per point.

    python bench/gram_large_n.py [--sizes 100000 1000000 10000000] [--chunk 65536]

For the bundled bunny model, accumulate G over N volumetric points (streamed chunk by chunk,
with the bias column) for each N, ascending, and report wall time, throughput, the process's
peak resident memory after each run (ru_maxrss, which only grows), and the top-10 eigenspace
similarity to the largest N's Gram.
"""

from __future__ import annotations

import argparse
import resource
import time

from genie_inr.checkpoint import bundled_bunny_checkpoint, load_checkpoint
from genie_inr.gram import sampled_gram
from genie_inr.modes import deformation_modes, subspace_similarity
from genie_inr.sampling import VolumetricSampling
from genie_inr.shapes import make_shape
from genie_inr.studies import machine_description


def peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100_000, 1_000_000, 10_000_000])
    parser.add_argument("--chunk", type=int, default=65536)
    args = parser.parse_args()

    model = load_checkpoint(bundled_bunny_checkpoint()).model
    placeholder = make_shape("sphere")  # volumetric sampling does not look at the shape
    baseline = peak_rss_mib()
    runs = []
    for n in sorted(args.sizes):
        t0 = time.perf_counter()
        gram = sampled_gram(model, placeholder, VolumetricSampling(), n, seed=1, chunk_size=args.chunk, progress=False)
        seconds = time.perf_counter() - t0
        runs.append((n, seconds, peak_rss_mib(), deformation_modes(gram)))
    reference = runs[-1][3].top(10)
    machine = machine_description("cpu")
    print(f"machine: {machine}; chunk {args.chunk}; peak RSS before the first Gram: {baseline:.0f} MiB\n")
    print("| N | seconds | points/s | peak RSS (MiB) | top-10 similarity to largest N |")
    print("|---|---|---|---|---|")
    for n, seconds, rss, modes in runs:
        sim = subspace_similarity(modes.top(10), reference).similarity
        print(f"| {n:,} | {seconds:.1f} | {n / seconds:,.0f} | {rss:.0f} | {sim:.5f} |")


if __name__ == "__main__":
    main()
