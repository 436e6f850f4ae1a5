"""Train the motion predictor, with checkpoints, TensorBoard logs and export.

Runs are reproducible: the model is initialised from `seed` and every random
draw (batch indices, input noise) comes from one generator whose state is
checkpointed, so on CPU a resumed run matches an uninterrupted one exactly.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Mapping
from dataclasses import asdict, dataclass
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
  load_dataset,
  split_by_clip,
)
from mjlab_psm.predictor.evaluate import evaluate_predictor
from mjlab_psm.predictor.export import export_predictor, predictor_metadata
from mjlab_psm.predictor.loading import LoadedPredictor
from mjlab_psm.predictor.losses import LossWeights, PredictorLoss
from mjlab_psm.predictor.model import MotionPredictor, PredictorConfig

CHECKPOINT_FORMAT = 1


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
  seed: int = 0
  device: str = "cpu"
  val_clips: tuple[str, ...] | None = None
  """Held-out clip names; None holds out the last clip in sorted order."""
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


class Trainer:
  """Model, optimiser, random generator and step: the state a checkpoint holds."""

  def __init__(
    self, ds: PredictorDataset, cfg: TrainConfig, model_cfg: PredictorConfig
  ):
    self.cfg = cfg
    self.model_cfg = model_cfg
    self.device = torch.device(cfg.device)
    with torch.random.fork_rng(devices=[]):
      torch.manual_seed(cfg.seed)
      model = MotionPredictor(model_cfg, ds.normalization())
    self.model = model.to(self.device)
    self.optimizer = torch.optim.Adam(
      self.model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay
    )
    self.generator = torch.Generator(device=self.device)
    self.generator.manual_seed(cfg.seed)
    self.step = 0
    self.best: dict[str, Any] | None = None
    """{"step", "loss", "model"}: the lowest validation loss seen so far."""
    weights = LossWeights(
      cfg.lambda_body, cfg.smooth_waist, cfg.smooth_foot, cfg.smooth_duty
    )
    self.loss = PredictorLoss(ds, weights, self.device)
    with torch.no_grad():
      self.history, self.command = self.model.normalize_inputs(
        torch.as_tensor(ds.history, device=self.device),
        torch.as_tensor(ds.command, device=self.device),
      )
      self.target = self.model.normalize_target(
        torch.as_tensor(ds.target, device=self.device)
      )
    if len(self.history) == 0:
      raise ValueError(f"{ds.source}: no training windows")

  def update(self) -> dict[str, torch.Tensor]:
    """One optimiser step; returns detached loss terms (no host sync)."""
    cfg, gen = self.cfg, self.generator
    idx = torch.randint(
      len(self.history), (cfg.batch_size,), generator=gen, device=self.device
    )
    history, command, target = self.history[idx], self.command[idx], self.target[idx]
    if cfg.mirror_augment:
      flip = torch.rand(cfg.batch_size, generator=gen, device=self.device) < 0.5
      m = self.loss
      history = torch.where(flip[:, None, None], m.mirror_history(history), history)
      command = torch.where(flip[:, None], m.mirror_command(command), command)
      target = torch.where(flip[:, None, None], m.mirror_target(target), target)
    if cfg.input_noise_std > 0:
      history = history + cfg.input_noise_std * torch.randn(
        history.shape, generator=gen, device=self.device
      )
      command = command + cfg.input_noise_std * torch.randn(
        command.shape, generator=gen, device=self.device
      )
    lambda_sym = cfg.lambda_sym(self.step)
    terms = self.loss(self.model, history, command, target, lambda_sym)
    self.optimizer.zero_grad(set_to_none=True)
    terms["total"].backward()
    grad_norm = torch.nn.utils.clip_grad_norm_(self.model.parameters(), cfg.grad_clip)
    self.optimizer.step()
    self.step += 1
    out = {k: v.detach() for k, v in terms.items()}
    out["grad_norm"] = grad_norm.detach()
    out["lambda_sym"] = torch.tensor(lambda_sym)
    return out

  @torch.no_grad()
  def validation_loss(self, val_ds: PredictorDataset, batch_size: int = 8192) -> float:
    """The data terms of the training loss (upper + lambda_body * gait,
    normalised, no input noise or symmetry term) on the held-out clips."""
    self.model.eval()
    history, command = self.model.normalize_inputs(
      torch.as_tensor(val_ds.history, device=self.device),
      torch.as_tensor(val_ds.command, device=self.device),
    )
    target = self.model.normalize_target(
      torch.as_tensor(val_ds.target, device=self.device)
    )
    total = torch.zeros((), device=self.device)
    for i in range(0, len(history), batch_size):
      batch = slice(i, i + batch_size)
      terms = self.loss(self.model, history[batch], command[batch], target[batch], 0.0)
      data = terms["upper"] + self.cfg.lambda_body * terms["gait"]
      total = total + data * len(history[batch])
    self.model.train()
    return float(total / len(history))

  def track_best(self, val_ds: PredictorDataset) -> float:
    """Validation loss now; keeps a copy of the weights if it is the lowest."""
    loss = self.validation_loss(val_ds)
    if self.best is None or loss < self.best["loss"]:
      weights = {k: v.detach().clone() for k, v in self.model.state_dict().items()}
      self.best = {"step": self.step, "loss": loss, "model": weights}
    return loss

  def restore_best(self) -> None:
    if self.best is not None:
      self.model.load_state_dict(self.best["model"])

  def state_dict(self, val_clips: tuple[str, ...]) -> dict[str, Any]:
    return {
      "format": CHECKPOINT_FORMAT,
      "step": self.step,
      "model": self.model.state_dict(),
      "optimizer": self.optimizer.state_dict(),
      "generator": self.generator.get_state(),
      "generator_device": self.device.type,
      "model_config": asdict(self.model_cfg),
      "train_config": asdict(self.cfg),
      "val_clips": list(val_clips),
      "best": self.best,
    }

  def load_state_dict(self, state: Mapping[str, Any]) -> None:
    # Checkpoints from before calibration existed lack output_scale; training
    # always runs uncalibrated, so ones is what they meant.
    ones = {"output_scale": torch.ones_like(self.model.output_scale)}
    self.model.load_state_dict({**ones, **state["model"]})
    self.optimizer.load_state_dict(state["optimizer"])
    self.step = int(state["step"])
    self.best = state.get("best")
    if self.best is not None:
      self.best = {**self.best, "model": {**ones, **self.best["model"]}}
    if state["generator_device"] == self.device.type:
      self.generator.set_state(state["generator"])
    else:
      # CPU and CUDA generator states are not interchangeable; the run goes on
      # reproducibly, but no longer matches an uninterrupted one.
      warnings.warn(
        f"resuming a {state['generator_device']} run on {self.device.type}: "
        "batch sampling is reseeded",
        stacklevel=2,
      )
      self.generator.manual_seed(self.cfg.seed + self.step)


def train(
  data: PredictorDataset | Mapping[str, Any] | str | Path,
  out_dir: str | Path,
  cfg: TrainConfig = TrainConfig(),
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
  ds = load_dataset(data)
  val_clips = (
    default_val_clips(ds.present_clips)
    if cfg.val_clips is None
    else tuple(cfg.val_clips)
  )
  train_ds, val_ds = split_by_clip(ds, val_clips)
  out = Path(out_dir)
  out.mkdir(parents=True, exist_ok=True)

  state = None
  if resume is not None:
    state = torch.load(resume, map_location=cfg.device, weights_only=True)
    if state.get("format") != CHECKPOINT_FORMAT:
      raise ValueError(
        f"{resume}: not a predictor checkpoint of format {CHECKPOINT_FORMAT}"
      )
    if tuple(state["val_clips"]) != val_clips:
      raise ValueError(
        f"{resume}: checkpoint held out {state['val_clips']}, this run holds out "
        f"{list(val_clips)}; resuming would leak held-out clips"
      )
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
  checkpoint = _checkpoint_path(out, trainer.step)
  if not checkpoint.is_file():  # resumed at or past the end: nothing ran
    _save_checkpoint(trainer, out, val_clips)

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
    "data": _data_summary(ds, train_ds, val_ds),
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
      _save_checkpoint(trainer, out, val_clips)
  bar.close()
  return last_train


def _data_summary(
  ds: PredictorDataset, train_ds: PredictorDataset, val_ds: PredictorDataset | None
) -> dict[str, Any]:
  return {
    "source": ds.source,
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


def _checkpoint_path(out: Path, step: int) -> Path:
  return out / "checkpoints" / f"step_{step:07d}.pt"


def _save_checkpoint(trainer: Trainer, out: Path, val_clips: tuple[str, ...]) -> Path:
  path = _checkpoint_path(out, trainer.step)
  path.parent.mkdir(parents=True, exist_ok=True)
  tmp = path.with_name(path.name + ".tmp")
  torch.save(trainer.state_dict(val_clips), tmp)
  tmp.replace(path)
  return path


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
