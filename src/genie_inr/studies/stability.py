"""Gram stability under sampling (paper section 4.1, Fig. 4).

(a) Band-width sweep: for each sampling setting, from thin bands to volumetric, two measures of
the top-k modes (k = 10):

- *reproducibility*: two independent draws of the same distribution, at several N;
- *agreement*: against the Gram of a large volumetric reference draw.

Each compares eigenvector sets by the subspace similarity ||U_a^T U_b||_F^2 / k and by the
mean mode-wise correlation |u_a,i . u_b,i| of matched (same-rank) eigenvectors.

(b) N sweep under volumetric sampling: top-k similarity against a reference from the largest N,
for k = 10, 20, 40, and the smallest N whose similarity reaches 0.99.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from genie_inr.checkpoint import Checkpoint, sampling_surface
from genie_inr.gram import sampled_gram
from genie_inr.modes import DeformationModes, deformation_modes, subspace_similarity
from genie_inr.sampling import BandSampling, Distribution, VolumetricSampling
from genie_inr.shapes import Shape
from genie_inr.studies.scales import StabilityScale


@dataclass
class StabilityResults:
    """Numbers of the stability study (see the module docstring)."""

    settings: list[str] = field(default_factory=list)
    reproducibility: dict[str, dict[int, dict[str, float]]] = field(default_factory=dict)
    """setting -> N -> {"similarity", "mode_correlation"}."""
    agreement: dict[str, dict[str, float]] = field(default_factory=dict)
    """setting -> {"similarity", "mode_correlation"} at the largest draw size."""
    n_sweep: dict[int, dict[int, float]] = field(default_factory=dict)
    """k -> N -> similarity to the largest-N reference."""
    recommended_n: int | None = None
    """Smallest N of the sweep whose top-10 similarity to the reference is >= 0.99."""

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-ready dict (integer keys become strings)."""
        return asdict(self)


def _compare(a: DeformationModes, b: DeformationModes, k: int) -> dict[str, float]:
    c = subspace_similarity(a.top(k), b.top(k))
    return {"similarity": c.similarity, "mode_correlation": float(np.mean(c.mode_correlations))}


def _setting_name(d: Distribution) -> str:
    return d.describe()


def run_stability_study(
    ckpt: Checkpoint,
    head: int = 0,
    base: Shape | None = None,
    scale: StabilityScale | None = None,
    bias: bool = True,
    seed: int = 0,
    progress: bool = True,
) -> StabilityResults:
    """Run both parts of the stability study on one model and return the numbers."""
    s = scale or StabilityScale()
    settings: list[Distribution] = [BandSampling(w) for w in s.band_widths]
    settings.append(VolumetricSampling())
    surface = sampling_surface(ckpt, head, base, BandSampling(0.01))
    model = ckpt.model
    seeds = iter(np.random.SeedSequence(seed).generate_state(4 * len(settings) * len(s.draw_sizes) + 64))

    def modes_of(dist: Distribution, n: int) -> DeformationModes:
        gram = sampled_gram(model, surface, dist, n, seed=int(next(seeds)), bias=bias, progress=progress)
        return deformation_modes(gram)

    results = StabilityResults(settings=[_setting_name(d) for d in settings])
    reference = modes_of(VolumetricSampling(), s.reference_size)
    for dist in settings:
        name = _setting_name(dist)
        results.reproducibility[name] = {}
        for n in s.draw_sizes:
            first = modes_of(dist, n)
            results.reproducibility[name][n] = _compare(first, modes_of(dist, n), s.k)
        results.agreement[name] = _compare(first, reference, s.k)

    sweep = {n: modes_of(VolumetricSampling(), n) for n in sorted(s.n_sweep)}
    largest = sweep[max(sweep)]
    for k in s.ks:
        results.n_sweep[k] = {n: subspace_similarity(m.top(k), largest.top(k)).similarity for n, m in sweep.items()}
    converged = [n for n, sim in results.n_sweep[s.ks[0]].items() if sim >= 0.99 and n != max(sweep)]
    results.recommended_n = min(converged) if converged else None
    return results
