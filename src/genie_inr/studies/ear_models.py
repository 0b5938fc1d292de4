"""The bunny ear edits of Table 4: the six withheld target shapes, and the span-enriched models edited toward them.

The targets are the shapes the external-edit study withholds (paper Sec. 4.5): ear-lift
interpolations 1-3 and ear-pull steps 2, 4 and the last of 7. Each sequence has its own
multi-head model, trained as in that study: the ear lift on its two end poses, the ear pull on
steps 0, 1, 3 and 5. Head 0, the edited one, is each sequence's first pose (ear lift: ears lowered;
ear pull: the bunny as scanned).
"""

from __future__ import annotations

import json
import logging
import time
from dataclasses import dataclass
from pathlib import Path

from genie_inr.checkpoint import Checkpoint, load_checkpoint, save_checkpoint
from genie_inr.errors import GenieInputError
from genie_inr.io import json_text, restore_nonfinite
from genie_inr.shapes import Shape
from genie_inr.studies.ear_sequences import ear_lift_sequence, ear_pull_sequence
from genie_inr.training import FitConfig, fit_sdf, resolve_fit_config

log = logging.getLogger(__name__)

#: Sequence lengths and the trained ear-pull steps of the external-edit study's defaults.
LIFT_STEPS = 5
PULL_STEPS = 7
PULL_TRAINED = (0, 1, 3, 5)


@dataclass(frozen=True)
class EarEditModel:
    """One sequence's multi-head model, where it is saved, and the targets it is edited toward."""

    name: str
    checkpoint: Checkpoint
    path: Path
    targets: list[Shape]
    fit_seconds: float | None
    """Training time, or None when the checkpoint was already there and was reused."""


def ear_edit_targets(base: Shape, lift_steps: int = LIFT_STEPS, pull_steps: int = PULL_STEPS) -> list[Shape]:
    """Return the six bunny targets of Table 4: ear-lift interpolations 1-3, ear-pull steps 2, 4 and the last.

    The same shapes the external-edit study withholds (its default sequences), in ``base``'s frame.
    """
    lift = ear_lift_sequence(base, lift_steps)
    pull = ear_pull_sequence(base, pull_steps)
    names = ["ear lift interp. 1", "ear lift interp. 2", "ear lift interp. 3"]
    names += ["ear pull interp. 1", "ear pull interp. 2", "ear pull extrap."]
    shapes = [*lift[1:4], pull[2], pull[4], pull[pull_steps - 1]]
    return [Shape(n, s.V, s.F, s.normalization) for n, s in zip(names, shapes, strict=True)]


def ear_edit_models(
    base: Shape,
    folder: Path,
    preset: str = "quick",
    steps: int | None = 1500,
    seed: int = 0,
    device: str = "cpu",
    num_points: int | None = None,
    progress: bool = True,
) -> list[EarEditModel]:
    """Return the ear-lift and ear-pull models with their three targets each; fit and save them into ``folder``.

    Parameters
    ----------
    base : the closed bunny (``make_shape("bunny-closed")``); the sequences deform it.
    folder : where the checkpoints ``ear-lift.safetensors`` and ``ear-pull.safetensors`` live. One
        already there is reused when its heads and training settings are the requested ones; one
        with other heads or settings is refused (both are checked before anything is fitted), so
        nothing there is overwritten.
    preset, steps, num_points, seed : the training (:func:`genie_inr.training.resolve_fit_config`); the
        defaults are the external study's quick scale. New fits are saved atomically.
    device, progress : where to train, and whether to show a progress bar.
    """
    folder.mkdir(parents=True, exist_ok=True)
    lift = ear_lift_sequence(base, LIFT_STEPS)
    pull = ear_pull_sequence(base, PULL_STEPS)
    targets = ear_edit_targets(base)
    config = resolve_fit_config(preset, overrides={"steps": steps, "num_points": num_points, "seed": seed})
    plans = [
        ("ear lift", [lift[0], lift[-1]], targets[:3]),
        ("ear pull", [pull[k] for k in PULL_TRAINED], targets[3:]),
    ]
    paths = [folder / f"{name.replace(' ', '-')}.safetensors" for name, _, _ in plans]
    reuse = [
        _reusable(path, [s.name for s in shapes], config) for path, (_, shapes, _) in zip(paths, plans, strict=True)
    ]
    models = []
    for path, reused, (name, shapes, wanted) in zip(paths, reuse, plans, strict=True):
        seconds = None
        head_names = [s.name for s in shapes]
        if reused:
            log.info("reusing the %s model %s", name, path)
        else:
            log.info("fitting the %s model (%d heads) into %s", name, len(shapes), path)
            t0 = time.perf_counter()
            fit = fit_sdf(shapes, config, device=device, progress=progress)
            seconds = time.perf_counter() - t0
            training = {
                "preset": preset,
                "config": config.to_dict(),
                "shapes": head_names,
                "final_loss": fit.final_loss,
                "seconds": fit.seconds,
                "device": str(device),
                "made_by": "genie_inr.studies.ear_edit_models",
            }
            save_checkpoint(path, Checkpoint(fit.model.cpu(), base.normalization, head_names, training))
        models.append(EarEditModel(name, load_checkpoint(path, device=device), path, wanted, seconds))
    return models


def _reusable(path: Path, head_names: list[str], config: FitConfig) -> bool:
    """Return whether ``path`` holds the wanted model; False if there is none; raise if it holds another one."""
    if not path.exists():
        return False
    found = load_checkpoint(path)
    if found.head_names != head_names:
        raise GenieInputError(
            f"{path} holds heads {found.head_names}, not the ear-edit model's {head_names}: move it away"
        )
    wanted = restore_nonfinite(json.loads(json_text(config.to_dict())))  # as the checkpoint stores and reads it
    if found.training.get("config") != wanted:
        had = found.training.get("config", {})
        raise GenieInputError(
            f"{path} was fitted with other settings (steps {had.get('steps')}, seed {had.get('seed')}) than asked "
            f"(steps {wanted.get('steps')}, seed {wanted.get('seed')}): move it away or ask for the same"
        )
    return True
