"""The training state (model, optimiser, random generator, step) and its checkpoints.

Runs are reproducible: the model is initialised from `seed` and every random
draw (batch indices, input noise) comes from one generator whose state is
checkpointed, so on CPU a resumed run matches an uninterrupted one exactly.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import asdict
from pathlib import Path
from typing import Any

import torch

from mjlab_psm.predictor.dataset import PredictorDataset
from mjlab_psm.predictor.losses import LossWeights, PredictorLoss
from mjlab_psm.predictor.model import (
  MotionPredictor,
  PredictorConfig,
  with_default_buffers,
)
from mjlab_psm.predictor.train_config import TrainConfig

CHECKPOINT_FORMAT = 1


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
      cfg.lambda_body,
      cfg.smooth_waist,
      cfg.smooth_foot,
      cfg.smooth_duty,
      cfg.joint_weights,
    )
    self.loss = PredictorLoss(ds, weights, self.device)
    self.mask = window_mask(ds, self.device)
    self.sample_weight = None
    if cfg.source_balance:
      sources = ds.window_sources
      counts = {name: int((sources == name).sum()) for name in set(sources)}
      weight = [counts[name] ** -cfg.source_balance for name in sources]
      self.sample_weight = torch.tensor(weight, device=self.device)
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

  def sample(self, count: int) -> torch.Tensor:
    """Indices of `count` windows drawn with replacement (`source_balance`)."""
    if self.sample_weight is None:
      return torch.randint(
        len(self.history), (count,), generator=self.generator, device=self.device
      )
    return torch.multinomial(
      self.sample_weight, count, replacement=True, generator=self.generator
    )

  def update(self) -> dict[str, torch.Tensor]:
    """One optimiser step; returns detached loss terms (no host sync)."""
    cfg, gen = self.cfg, self.generator
    idx = self.sample(cfg.batch_size)
    history, command, target = self.history[idx], self.command[idx], self.target[idx]
    mask = None if self.mask is None else self.mask[idx]
    if cfg.mirror_augment:
      flip = torch.rand(cfg.batch_size, generator=gen, device=self.device) < 0.5
      m = self.loss
      history = torch.where(flip[:, None, None], m.mirror_history(history), history)
      command = torch.where(flip[:, None], m.mirror_command(command), command)
      target = torch.where(flip[:, None, None], m.mirror_target(target), target)
      if mask is not None:
        mask = torch.where(flip[:, None], mask[:, m.mirror_target.perm], mask)
    if cfg.input_noise_std > 0:
      history = history + cfg.input_noise_std * torch.randn(
        history.shape, generator=gen, device=self.device
      )
      command = command + cfg.input_noise_std * torch.randn(
        command.shape, generator=gen, device=self.device
      )
    lambda_sym = cfg.lambda_sym(self.step)
    terms = self.loss(self.model, history, command, target, lambda_sym, mask)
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
    mask = window_mask(val_ds, self.device)
    total = torch.zeros((), device=self.device)
    for i in range(0, len(history), batch_size):
      batch = slice(i, i + batch_size)
      terms = self.loss(
        self.model,
        history[batch],
        command[batch],
        target[batch],
        0.0,
        None if mask is None else mask[batch],
      )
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
    # Checkpoints from before calibration and the posture head existed lack
    # their buffers; training runs without either, as those files meant.
    self.model.load_state_dict(with_default_buffers(self.model, state["model"]))
    self.optimizer.load_state_dict(state["optimizer"])
    self.step = int(state["step"])
    self.best = state.get("best")
    if self.best is not None:
      model = with_default_buffers(self.model, self.best["model"])
      self.best = {**self.best, "model": model}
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


def window_mask(ds: PredictorDataset, device: torch.device) -> torch.Tensor | None:
  """(N, target channels) bool on `device`: what each window's source measured."""
  mask = ds.window_mask()
  return None if mask is None else torch.as_tensor(mask, device=device)


def checkpoint_path(out: Path, step: int) -> Path:
  return out / "checkpoints" / f"step_{step:07d}.pt"


def save_checkpoint(trainer: Trainer, out: Path, val_clips: tuple[str, ...]) -> Path:
  path = checkpoint_path(out, trainer.step)
  path.parent.mkdir(parents=True, exist_ok=True)
  tmp = path.with_name(path.name + ".tmp")
  torch.save(trainer.state_dict(val_clips), tmp)
  tmp.replace(path)
  return path


def load_checkpoint(
  path: str | Path, device: str, val_clips: tuple[str, ...]
) -> dict[str, Any]:
  """A checkpoint to resume from, refused if of another format or split."""
  state = torch.load(path, map_location=device, weights_only=True)
  if state.get("format") != CHECKPOINT_FORMAT:
    raise ValueError(
      f"{path}: not a predictor checkpoint of format {CHECKPOINT_FORMAT}"
    )
  if tuple(state["val_clips"]) != val_clips:
    raise ValueError(
      f"{path}: checkpoint held out {state['val_clips']}, this run holds out "
      f"{list(val_clips)}; resuming would leak held-out clips"
    )
  return state
