"""The demo behind ``genie-inr demo``."""

from genie_inr.demo.bunny_demo import (
    BUNNY_CAPTION,
    DEMO_RESOLUTION,
    DemoResult,
    bundled_bunny_checkpoint,
    run_bunny_demo,
)

__all__ = ["BUNNY_CAPTION", "DEMO_RESOLUTION", "DemoResult", "bundled_bunny_checkpoint", "run_bunny_demo"]
