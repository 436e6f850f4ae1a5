"""Loading the frozen predictor for the simulator side, checked against the layout."""

from __future__ import annotations

import torch

from mjlab_psm.constants import (
  CONTROL_FPS,
  HISTORY_LEN,
  HORIZON,
  bundled_predictor_path,
)
from mjlab_psm.features.layout import FEATURE_VERSION, FeatureLayout
from mjlab_psm.predictor import PredictorFileError, load_predictor


def load_style_predictor(
  path: str, layout: FeatureLayout, device: str
) -> torch.nn.Module:
  """The predictor module (TorchScript or rebuilt from a state dict), refused
  with a clear error if it does not fit."""
  loaded = load_predictor(
    path or bundled_predictor_path(),
    expected_history_names=layout.history_names,
    expected_target_names=layout.target_names,
    expected_command_names=layout.command_names,
    history_len=HISTORY_LEN,
    horizon=HORIZON,
    fps=CONTROL_FPS,
    device=device,
  )
  version = loaded.metadata.get("feature_version")
  if version != FEATURE_VERSION:
    raise PredictorFileError(
      f"{loaded.path}: trained on features {version!r}, this code computes "
      f"{FEATURE_VERSION!r}; retrain or use a matching mjlab-psm version"
    )
  return loaded.module
