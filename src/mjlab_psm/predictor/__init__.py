"""Standalone PSM motion predictor: lower-body history + command -> upper-body future.

Depends on torch, numpy and scipy only (never on mjlab), so it can be trained and
checked on any machine and loaded by the RL side as one file (TorchScript by
default, or a state dict: `export_predictor`).
"""

from mjlab_psm.constants import GAIT_NAMES, GAIT_UNITS
from mjlab_psm.predictor.dataset import (
  MirrorTable,
  PredictorDataset,
  default_val_clips,
  split_by_clip,
)
from mjlab_psm.predictor.dataset_file import load_dataset
from mjlab_psm.predictor.evaluate import evaluate_predictor, format_table
from mjlab_psm.predictor.export import export_predictor, predictor_metadata
from mjlab_psm.predictor.loading import (
  LoadedPredictor,
  PredictorFileError,
  load_predictor,
)
from mjlab_psm.predictor.model import MotionPredictor, PredictorConfig
from mjlab_psm.predictor.train import TrainConfig, Trainer, TrainResult, train

__all__ = [
  "GAIT_UNITS",
  "GAIT_NAMES",
  "LoadedPredictor",
  "MirrorTable",
  "MotionPredictor",
  "PredictorConfig",
  "PredictorDataset",
  "PredictorFileError",
  "TrainConfig",
  "TrainResult",
  "Trainer",
  "default_val_clips",
  "evaluate_predictor",
  "export_predictor",
  "format_table",
  "load_dataset",
  "load_predictor",
  "predictor_metadata",
  "split_by_clip",
  "train",
]
