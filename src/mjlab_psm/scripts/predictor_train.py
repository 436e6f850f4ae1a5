"""`mjlab-psm predictor train`: the motion predictor, trained and exported."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import tyro

from mjlab_psm.constants import PredictorFormat
from mjlab_psm.inputs import (
  check_at_least,
  check_predictor_checkpoint,
  check_windows_or_clips,
  use_device,
)
from mjlab_psm.scripts import EMPTY_BY_DEFAULT


@dataclass
class PredictorTrain:
  """Train the motion predictor and export it (TorchScript + model card)."""

  data: Path
  """Windows (.npz from `data build`), a directory of clips (one source, or a folder of sources: docs/data.md) or one clip file."""
  out: Path
  """Output directory: predictor.pt, predictor.md, checkpoints/, tensorboard/."""
  updates: int = 45_000
  """Gradient updates (the paper's schedule: 45,000; pass fewer for a CPU run)."""
  device: str = "cpu"
  """Torch device, e.g. 'cpu' or 'cuda'."""
  seed: int = 0
  """Initialisation and window-sampling seed."""
  exclude: Annotated[tuple[str, ...], EMPTY_BY_DEFAULT] = ()
  """Clip or source names to leave out when --data is a directory (held-out clips)."""
  val_clips: Annotated[tuple[str, ...], EMPTY_BY_DEFAULT] = ()
  """Validation clips (split by clip); empty: the last training clip of each source with several."""
  symmetry: bool = True
  """The mirror-symmetry loss; `--no-symmetry` is the ablation without it."""
  mirror_augment: bool = False
  """Mirror each sampled window with probability 1/2 (`TrainConfig.mirror_augment`)."""
  source_balance: float = 0.0
  """Draw windows with probability proportional to (windows of their source)^-this: 0 weighs sources by their size, 1 draws every source alike (`TrainConfig.source_balance`)."""
  joint_weights: Annotated[dict[str, float], EMPTY_BY_DEFAULT] = dataclasses.field(
    default_factory=dict
  )
  """Upper-body loss weight of the joints whose name contains a key, e.g. `--joint-weights wrist 0.25`; others 1 (`TrainConfig.joint_weights`)."""
  center_history: bool = False
  """Feed the GRU each window's joints minus their window mean (a new model; ignored with --resume-from, which keeps the checkpoint's model config)."""
  calibrate: bool = False
  """Shrink the exported forecast toward the training mean, per channel, by factors fitted on the validation clips: lower RMSE on unseen subjects, damped arm swing (`TrainConfig.calibrate`)."""
  keep_last: bool = False
  """Export the last update's weights instead of those with the lowest validation loss (`TrainConfig.keep_best`)."""
  resume_from: Annotated[Path | None, tyro.conf.arg(aliases=("--resume",))] = None
  """Checkpoint to continue from (same data and split), as `train --resume-from` does for policies."""
  file_format: PredictorFormat = "torchscript"
  """predictor.pt as TorchScript (loads with plain `torch.jit.load`) or as a state dict (loads with `mjlab_psm.predictor.load_predictor`, no TorchScript)."""


def run(args: PredictorTrain) -> None:
  use_device(args.device)
  check_windows_or_clips("--data", args.data)
  check_at_least("--updates", args.updates, 1)
  if args.resume_from is not None:
    check_predictor_checkpoint("--resume-from", args.resume_from)
  from mjlab_psm.predictor import PredictorConfig, TrainConfig, format_table
  from mjlab_psm.predictor import train as train_predictor

  cfg = TrainConfig(
    updates=args.updates,
    device=args.device,
    seed=args.seed,
    val_clips=args.val_clips or None,
    lambda_sym_max=TrainConfig.lambda_sym_max if args.symmetry else 0.0,
    calibrate=args.calibrate,
    keep_best=not args.keep_last,
    mirror_augment=args.mirror_augment,
    source_balance=args.source_balance,
    joint_weights=dict(args.joint_weights),
  )
  from mjlab_psm.features.dataset import windows_source

  result = train_predictor(
    windows_source(args.data, exclude=args.exclude),
    args.out,
    cfg,
    model_cfg=PredictorConfig(center_history=True) if args.center_history else None,
    resume=args.resume_from,
    file_format=args.file_format,
  )
  print(format_table(result.metrics))
  print(f"exported the weights of update {result.selected_step} of {result.step}")
  print(f"wrote {result.predictor_path} and {result.model_card_path}")
