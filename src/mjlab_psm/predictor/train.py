"""Train the motion predictor: the update loop, its logs and the export.

`train` runs `Trainer` (`predictor.trainer`: the state and its checkpoints) for
`TrainConfig.updates`, logs to TensorBoard, keeps the validation-best weights,
optionally calibrates, and exports the predictor file and its model card.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import asdict
from pathlib import Path
from typing import Any

import torch
from tqdm import tqdm

from mjlab_psm.constants import PredictorFormat
from mjlab_psm.predictor.calibration import calibration_summary, fit_calibration
from mjlab_psm.predictor.card import write_model_card
from mjlab_psm.predictor.dataset import (
  VELOCITY_DIM,
  PredictorDataset,
  default_val_clips,
  split_by_clip,
)
from mjlab_psm.predictor.dataset_file import load_dataset
from mjlab_psm.predictor.evaluate import evaluate_predictor
from mjlab_psm.predictor.export import export_predictor, predictor_metadata
from mjlab_psm.predictor.loading import LoadedPredictor
from mjlab_psm.predictor.model import PredictorConfig
from mjlab_psm.predictor.train_config import TrainConfig, TrainResult
from mjlab_psm.predictor.trainer import (
  Trainer,
  checkpoint_path,
  load_checkpoint,
  save_checkpoint,
)

__all__ = ["TrainConfig", "TrainResult", "Trainer", "model_config_for", "train"]


def train(
  data: PredictorDataset | Mapping[str, Any] | str | Path,
  out_dir: str | Path,
  cfg: TrainConfig | None = None,
  *,
  model_cfg: PredictorConfig | None = None,
  resume: str | Path | None = None,
  progress: bool = True,
  file_format: PredictorFormat = "torchscript",
) -> TrainResult:
  """Train on `data` (an .npz path or loaded dataset) and export into `out_dir`.

  Writes `checkpoints/step_XXXXXXX.pt` (every `checkpoint_every` updates and at
  the end), TensorBoard logs, `predictor.pt` (with metadata, in `file_format`:
  TorchScript, or a state dict that loads without it) and `predictor.md`
  (model card). The exported weights are the validation-best
  ones unless `cfg.keep_best` is off or there are no held-out clips. With
  `resume`, continues from that checkpoint's step up to `cfg.updates`, with
  the checkpoint's model config and split.
  """
  cfg = cfg or TrainConfig()
  ds = load_dataset(data)
  left_out = tuple(s for s in ds.present_sources if s in ds.evaluation_only)
  if left_out:
    ds = ds.select_sources(s for s in ds.present_sources if s not in left_out)
  val_clips = (
    default_val_clips(ds.present_clips, ds.clip_sources_of(ds.present_clips))
    if cfg.val_clips is None
    else tuple(cfg.val_clips)
  )
  train_ds, val_ds = split_by_clip(ds, val_clips)
  out = Path(out_dir)
  out.mkdir(parents=True, exist_ok=True)

  state = None
  if resume is not None:
    state = load_checkpoint(resume, cfg.device, val_clips)
    saved = dict(
      state["model_config"], mlp_hidden=tuple(state["model_config"]["mlp_hidden"])
    )
    model_cfg = PredictorConfig(**saved)
  model_cfg = model_config_for(ds, model_cfg)

  trainer = Trainer(train_ds, cfg, model_cfg)
  if state is not None:
    trainer.load_state_dict(state)
  view = LoadedPredictor(
    trainer.model, predictor_metadata(train_ds, model_cfg), trainer.device
  )

  # Imported here: tensorboard is slow to import and only training needs it.
  from torch.utils.tensorboard import SummaryWriter

  writer = SummaryWriter(cfg.log_dir or str(out / "tensorboard"))
  last_train = _run(trainer, writer, view, val_ds, out, val_clips, progress)
  checkpoint = checkpoint_path(out, trainer.step)
  if not checkpoint.is_file():  # resumed at or past the end: nothing ran
    save_checkpoint(trainer, out, val_clips)

  selected = {"step": trainer.step, "rule": "last"}
  if cfg.keep_best and val_ds is not None and trainer.best is not None:
    trainer.restore_best()
    selected = {
      "step": trainer.best["step"],
      "rule": "lowest validation loss",
      "val_loss": trainer.best["loss"],
    }
  eval_ds = val_ds if val_ds is not None else train_ds
  metrics = evaluate_predictor(view, eval_ds, train_data=train_ds)
  split = "validation" if val_ds is not None else "train"
  calibration = None
  if cfg.calibrate and val_ds is not None:
    scale = fit_calibration(view, val_ds)
    calibration = calibration_summary(scale, val_ds.present_clips)
    calibration["uncalibrated_metrics"] = metrics
    trainer.model.set_output_scale(scale)
    metrics = evaluate_predictor(view, eval_ds, train_data=train_ds)
    split = "calibrated validation"
  writer.add_scalar(
    "final/upper_body_rmse", metrics["upper_body_rmse"]["predictor"], trainer.step
  )
  writer.close()
  training = {
    "config": asdict(cfg),
    "final_step": trainer.step,
    "selected": selected,
    "final_train_losses": last_train,
    "metrics": metrics,
    "metrics_split": split,
    "data": _data_summary(ds, train_ds, val_ds, left_out),
  }
  metadata = predictor_metadata(
    train_ds, model_cfg, training=training, calibration=calibration
  )
  predictor_path = export_predictor(
    trainer.model, out / "predictor.pt", metadata, file_format
  )
  card = write_model_card(out / "predictor.md", metadata)
  return TrainResult(
    out,
    predictor_path,
    card,
    checkpoint,
    trainer.step,
    selected["step"],
    val_clips,
    metrics,
  )


def _run(
  trainer: Trainer,
  writer: Any,
  view: LoadedPredictor,
  val_ds: PredictorDataset | None,
  out: Path,
  val_clips: tuple[str, ...],
  progress: bool,
) -> dict[str, float]:
  """The update loop with logging, evaluation and checkpoints; returns the last
  logged training losses. Losses stay on the device between logs (no sync)."""
  cfg = trainer.cfg
  bar = tqdm(
    total=cfg.updates, initial=trainer.step, disable=not progress, desc="predictor"
  )
  sums: dict[str, torch.Tensor] = {}
  count = 0
  last_train: dict[str, float] = {}
  postfix: dict[str, float] = {}
  while trainer.step < cfg.updates:
    for k, v in trainer.update().items():
      sums[k] = sums[k] + v if k in sums else v
    count += 1
    step = trainer.step
    bar.update(1)
    last = step == cfg.updates
    if step % cfg.log_every == 0 or last:
      last_train = {k: float(v) / count for k, v in sums.items()}
      for k, v in last_train.items():
        writer.add_scalar(f"train/{k}", v, step)
      sums, count = {}, 0
      postfix.update(loss=last_train["total"], sym=last_train["sym"])
      bar.set_postfix(postfix, refresh=False)
    if val_ds is not None and (step % cfg.select_every == 0 or last):
      val_loss = trainer.track_best(val_ds)
      writer.add_scalar("val/loss", val_loss, step)
      postfix["best"] = trainer.best["step"]
    if val_ds is not None and (step % cfg.eval_every == 0 or last):
      metrics = evaluate_predictor(view, val_ds)
      _log_metrics(writer, metrics, step)
      postfix["val_rmse"] = metrics["upper_body_rmse"]["predictor"]
      bar.set_postfix(postfix, refresh=False)
    if step % cfg.checkpoint_every == 0 or last:
      save_checkpoint(trainer, out, val_clips)
  bar.close()
  return last_train


def _data_summary(
  ds: PredictorDataset,
  train_ds: PredictorDataset,
  val_ds: PredictorDataset | None,
  left_out: tuple[str, ...],
) -> dict[str, Any]:
  sources = {}
  for name in train_ds.present_sources:
    part = train_ds.select_sources([name])
    sources[name] = {
      "licence": ds.source_licences.get(name, ""),
      "train_clips": list(part.present_clips),
      "train_windows": part.num_windows,
    }
  return {
    "source": ds.source,
    "sources": sources,
    "left_out_sources": list(left_out),
    "train_clips": list(train_ds.present_clips),
    "val_clips": list(val_ds.present_clips) if val_ds is not None else [],
    "train_windows": train_ds.num_windows,
    "val_windows": val_ds.num_windows if val_ds is not None else 0,
    "train_minutes": train_ds.minutes,
    "val_minutes": val_ds.minutes if val_ds is not None else 0.0,
  }


def model_config_for(
  ds: PredictorDataset, cfg: PredictorConfig | None
) -> PredictorConfig:
  """Default dims from the dataset; a given config must agree with it."""
  dims = {
    "history_len": ds.history_len,
    "horizon": ds.horizon,
    "gru_input_dim": len(ds.history_names) - VELOCITY_DIM,
    "velocity_dim": VELOCITY_DIM,
    "command_dim": len(ds.command_names),
    "target_dim": len(ds.target_names),
  }
  if cfg is None:
    return dataclasses.replace(PredictorConfig(), **dims)
  wrong = {k: (getattr(cfg, k), v) for k, v in dims.items() if getattr(cfg, k) != v}
  if wrong:
    raise ValueError(
      f"{ds.source}: model config disagrees with the data (config, data): {wrong}"
    )
  return cfg


def _log_metrics(writer: Any, metrics: Mapping[str, Any], step: int) -> None:
  writer.add_scalar(
    "val/upper_body_rmse", metrics["upper_body_rmse"]["predictor"], step
  )
  writer.add_scalar("val/symmetry_error", metrics["symmetry_error"], step)
  writer.add_scalar(
    "val/mean_pose_rmse", metrics["baselines"]["mean_pose"]["upper_body_rmse"], step
  )
  for name, err in metrics["gait_error"].items():
    writer.add_scalar(f"val/gait/{name}", err, step)
