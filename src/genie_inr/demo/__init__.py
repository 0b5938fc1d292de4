"""The demo behind ``genie-inr demo``.

The bundled-model names re-exported here moved to :mod:`genie_inr.checkpoint`; they stay importable
from here for one release.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.checkpoint.bundled import (
        BUNDLED_MODELS,
        BUNNY_CAPTION,
        bundled_bunny_checkpoint,
        bundled_checkpoint,
        model_path,
    )
    from genie_inr.demo.bunny_demo import DemoResult, run_bunny_demo
    from genie_inr.demo.defaults import DEMO_RESOLUTION
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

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
