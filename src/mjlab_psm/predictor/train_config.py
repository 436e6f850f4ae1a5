"""What a predictor training run is told (`TrainConfig`) and what it returns."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class TrainConfig:
  updates: int = 45_000
  """The paper's schedule."""
  batch_size: int = 512
  lr: float = 1e-3
  weight_decay: float = 1e-5
  grad_clip: float = 1.0
  lambda_body: float = 1.0
  """Weight of the gait-descriptor error relative to the upper-body error."""
  lambda_sym_max: float = 0.1
  """Symmetry-loss weight after the ramp; 0 is the no-symmetry ablation."""
  sym_ramp_updates: int = 2500
  """lambda_sym grows linearly from 0 to lambda_sym_max over these updates."""
  input_noise_std: float = 0.01
  """Gaussian noise on normalised history and command during training."""
  mirror_augment: bool = False
  """Mirror each sampled window (history, command and target) with
  probability 1/2: left-right symmetric data by construction, and twice the
  gaits to learn from (each subject's mirror image is a plausible walker)."""
  smooth_waist: float = 1e-2
  smooth_foot: float = 1e-2
  smooth_duty: float = 1e-2
  joint_weights: dict[str, float] = field(default_factory=dict)
  """Loss weight of the upper-body joints whose name contains a key (e.g.
  {"wrist": 0.25}), the others 1: to discount joints whose motion is more the
  retargeting's convention than the subject's."""
  source_balance: float = 0.0
  """Windows are drawn with probability proportional to (windows of their
  source)^-source_balance: 0 draws every window alike, so sources weigh by
  their size; 1 draws every source alike."""
  seed: int = 0
  device: str = "cpu"
  val_clips: tuple[str, ...] | None = None
  """Held-out clip names; None holds out the last clip in sorted order of
  every source with more than one (`default_val_clips`)."""
  calibrate: bool = False
  """After training, fit per-channel shrinkage toward the training mean on the
  held-out clips (`calibration.fit_calibration`); the exported file applies
  it. Opt-in: on a subject it never saw it buys a little RMSE by damping the
  forecast, a weaker target for the style reward (results/README.md, "Why
  the style gap is small"). Without held-out clips it is skipped."""
  keep_best: bool = True
  """With held-out clips, export the weights with the lowest validation loss
  (`Trainer.validation_loss`, checked every `select_every` updates) rather
  than the last: the schedule runs in full, but with few training subjects
  the held-out error starts rising long before the training loss stops
  falling."""
  select_every: int = 100
  eval_every: int = 1000
  checkpoint_every: int = 5000
  log_every: int = 50
  log_dir: str | None = None
  """TensorBoard directory; None means `<out_dir>/tensorboard`."""

  def lambda_sym(self, step: int) -> float:
    if self.sym_ramp_updates <= 0:
      return self.lambda_sym_max
    return self.lambda_sym_max * min(1.0, step / self.sym_ramp_updates)


@dataclass(frozen=True)
class TrainResult:
  out_dir: Path
  predictor_path: Path
  model_card_path: Path
  checkpoint_path: Path
  step: int
  """Updates run."""
  selected_step: int
  """The update whose weights were exported (`TrainConfig.keep_best`)."""
  val_clips: tuple[str, ...]
  metrics: dict[str, Any]
  """`evaluate_predictor` on the held-out clips (training clips if none), of
  the exported (calibrated, if so configured) model."""
