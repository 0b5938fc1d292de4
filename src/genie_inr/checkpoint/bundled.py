"""The checkpoints shipped with the package, by name, and the attribution to draw under their pictures.

Each file in ``genie_inr/checkpoint/data`` has a ``.md`` beside it with the command that made it.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

#: The attribution drawn under every picture of the Stanford bunny (see ``genie_inr/shapes/data/ATTRIBUTION.md``).
BUNNY_CAPTION = "Stanford Bunny: Stanford 3D Scanning Repository (Turk & Levoy 1994)"

#: Bundled checkpoints by shape name.
BUNDLED_MODELS = {"bunny": "bunny-quick.safetensors", "double-torus": "double-torus-quick.safetensors"}


def bundled_checkpoint(name: str) -> Path:
    """Return the path of a bundled checkpoint: ``bunny`` or ``double-torus`` (see checkpoint/data/*.md)."""
    return Path(str(resources.files("genie_inr.checkpoint") / "data" / BUNDLED_MODELS[name]))


def bundled_bunny_checkpoint() -> Path:
    """Return the path of the bundled bunny checkpoint (see checkpoint/data/bunny-quick.md)."""
    return bundled_checkpoint("bunny")


def model_path(name_or_path: str) -> Path:
    """Return a checkpoint path: a bundled model's name (``bunny``, ``double-torus``) or a file path."""
    if name_or_path in BUNDLED_MODELS and not Path(name_or_path).exists():
        return bundled_checkpoint(name_or_path)
    return Path(name_or_path)


def model_caption(path: str | os.PathLike[str]) -> str | None:
    """Return the attribution to draw under pictures of the model at ``path``: the bunny's, or None."""
    return BUNNY_CAPTION if "bunny" in Path(path).name else None
