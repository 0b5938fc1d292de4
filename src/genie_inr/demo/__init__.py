"""The demo behind ``genie-inr demo``."""

from genie_inr.demo.bunny_demo import (
    BUNDLED_MODELS,
    BUNNY_CAPTION,
    DEMO_RESOLUTION,
    DemoResult,
    bundled_bunny_checkpoint,
    bundled_checkpoint,
    model_path,
    run_bunny_demo,
)

__all__ = [
    "BUNDLED_MODELS",
    "bundled_checkpoint",
    "model_path",
    "BUNNY_CAPTION",
    "DEMO_RESOLUTION",
    "DemoResult",
    "bundled_bunny_checkpoint",
    "run_bunny_demo",
]
