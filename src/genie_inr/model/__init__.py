"""The network: the authors' multi-head SIREN, and batched evaluation."""

from genie_inr.model.evaluation import evaluate_sdf, model_device
from genie_inr.model.siren import SineLayer, Siren, SirenConfig

__all__ = ["SineLayer", "Siren", "SirenConfig", "evaluate_sdf", "model_device"]
