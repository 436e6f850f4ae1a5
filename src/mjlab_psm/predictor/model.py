"""The motion predictor network: lower-body history + command -> upper-body future."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import torch
from torch import Tensor, nn

_STAT_NAMES = (
  "history_mean",
  "history_std",
  "command_mean",
  "command_std",
  "target_mean",
  "target_std",
)


@dataclass(frozen=True)
class PredictorConfig:
  history_len: int = 25
  horizon: int = 10
  gru_input_dim: int = 14
  """History channels 0..13 (joints, feet) go through the GRU."""
  velocity_dim: int = 3
  """Trailing history channels (root vx, vy, wz), summarised by mean and latest."""
  command_dim: int = 18
  target_dim: int = 25
  gru_hidden: int = 128
  mlp_hidden: tuple[int, ...] = (256, 256)
  gru_layers: int = 1
  center_history: bool = False
  """Feed the GRU each window's joints and feet minus their window mean: the
  gait's shape without the static posture that identifies a subject."""

  @property
  def history_dim(self) -> int:
    return self.gru_input_dim + self.velocity_dim


class MotionPredictor(nn.Module):
  """GRU over the history, MLP head over [embedding, velocity summary, command].

  `forward` takes raw history (B, history_len, 17) and command (B, 18) and
  returns raw targets (B, horizon, 25); normalisation stats are buffers, so the
  exported file is self-contained. Training works on `forward_normalized`.
  `forward` also applies `output_scale`, per-channel shrinkage of the forecast
  toward `target_mean` (ones until `train` calibrates it on held-out clips),
  and adds the posture head, an affine map of the window-mean normalised
  history (zeros until `predictor posture` fits it: `posture.py`).

  The GRU is a stack of one-layer `nn.GRU`s. Eagerly they run as usual (with
  cuDNN's flattened weights on GPU); scripted, each runs through `torch.gru` on
  its weights read at call time, because a scripted `nn.GRU` keeps a stale list
  of its weights and a loaded module moved with `.to(device)` would still
  compute with the old tensors. On GPU the scripted path therefore lets cuDNN
  compact the (small) weights on each call, and warns once that it does.
  """

  def __init__(
    self,
    cfg: PredictorConfig = PredictorConfig(),
    normalization: Mapping[str, np.ndarray | Tensor] | None = None,
  ):
    super().__init__()
    self.history_len = cfg.history_len
    self.horizon = cfg.horizon
    self.gru_input_dim = cfg.gru_input_dim
    self.history_dim = cfg.history_dim
    self.command_dim = cfg.command_dim
    self.target_dim = cfg.target_dim
    self.gru_hidden = cfg.gru_hidden
    self.center_history = cfg.center_history
    self.gru = nn.ModuleList(
      nn.GRU(
        cfg.gru_input_dim if i == 0 else cfg.gru_hidden,
        cfg.gru_hidden,
        1,
        batch_first=True,
      )
      for i in range(cfg.gru_layers)
    )
    layers: list[nn.Module] = []
    width = cfg.gru_hidden + 2 * cfg.velocity_dim + cfg.command_dim
    for hidden in cfg.mlp_hidden:
      layers += [nn.Linear(width, hidden), nn.ELU()]
      width = hidden
    layers.append(nn.Linear(width, cfg.horizon * cfg.target_dim))
    self.head = nn.Sequential(*layers)
    sizes = {
      "history": cfg.history_dim,
      "command": cfg.command_dim,
      "target": cfg.target_dim,
    }
    norm = normalization or {}
    for name in _STAT_NAMES:
      group, kind = name.split("_")
      default = (
        torch.zeros(sizes[group]) if kind == "mean" else torch.ones(sizes[group])
      )
      value = torch.as_tensor(norm.get(name, default), dtype=torch.float32)
      if value.shape != (sizes[group],):
        raise ValueError(f"{name} must have shape ({sizes[group]},), got {value.shape}")
      self.register_buffer(name, value.clone())
    self.register_buffer("output_scale", torch.ones(cfg.target_dim))
    self.register_buffer("posture_weight", torch.zeros(cfg.history_dim, cfg.target_dim))
    self.register_buffer("posture_bias", torch.zeros(cfg.target_dim))

  def set_posture(self, weight: np.ndarray | Tensor, bias: np.ndarray | Tensor) -> None:
    """Forecast gains `mean_t(normalised history) @ weight + bias` (`posture.py`)."""
    for name, value in (("posture_weight", weight), ("posture_bias", bias)):
      buffer = getattr(self, name)
      value = torch.as_tensor(value, dtype=torch.float32)
      if value.shape != buffer.shape:
        raise ValueError(
          f"{name} must have shape {tuple(buffer.shape)}, got {tuple(value.shape)}"
        )
      buffer.copy_(value)

  def set_output_scale(self, scale: np.ndarray | Tensor) -> None:
    """Forecast becomes target_mean + scale * (uncalibrated - target_mean)."""
    value = torch.as_tensor(scale, dtype=torch.float32)
    if value.shape != self.output_scale.shape:
      raise ValueError(
        f"output_scale must have shape {tuple(self.output_scale.shape)}, "
        f"got {tuple(value.shape)}"
      )
    self.output_scale.copy_(value)

  def normalize_inputs(self, history: Tensor, command: Tensor) -> tuple[Tensor, Tensor]:
    return (
      (history - self.history_mean) / self.history_std,
      (command - self.command_mean) / self.command_std,
    )

  def normalize_target(self, target: Tensor) -> Tensor:
    return (target - self.target_mean) / self.target_std

  def forward_normalized(self, history: Tensor, command: Tensor) -> Tensor:
    """Normalised history and command -> normalised targets (B, horizon, target_dim)."""
    x = history[..., : self.gru_input_dim]
    if self.center_history:
      x = x - x.mean(dim=1, keepdim=True)
    h0 = torch.zeros(1, x.shape[0], self.gru_hidden, dtype=x.dtype, device=x.device)
    h = h0
    for layer in self.gru:
      if torch.jit.is_scripting():
        weights = [
          layer.weight_ih_l0,
          layer.weight_hh_l0,
          layer.bias_ih_l0,
          layer.bias_hh_l0,
        ]
        x, h = torch.gru(x, h0, weights, True, 1, 0.0, self.training, False, True)
      else:
        x, h = layer(x, h0)
    vel = history[..., self.gru_input_dim :]
    features = torch.cat([h[-1], vel.mean(dim=1), vel[:, -1], command], dim=-1)
    return self.head(features).view(-1, self.horizon, self.target_dim)

  def forward(self, history: Tensor, command: Tensor) -> Tensor:
    """Raw history (B, history_len, history_dim), raw command (B, command_dim)."""
    if history.dim() != 3 or history.shape[1] != self.history_len:
      raise ValueError("history must be (batch, history_len, history_dim)")
    if history.shape[2] != self.history_dim:
      raise ValueError("history has the wrong number of channels")
    if command.dim() != 2 or command.shape[1] != self.command_dim:
      raise ValueError("command must be (batch, command_dim)")
    h, c = self.normalize_inputs(history, command)
    scale = self.target_std * self.output_scale
    posture = h.mean(dim=1) @ self.posture_weight + self.posture_bias
    return self.forward_normalized(h, c) * scale + (self.target_mean + posture)[:, None]


def with_default_buffers(model: MotionPredictor, state: Mapping[str, Tensor]) -> dict:
  """`state` with the buffers it lacks (older files) filled as they meant:
  no calibration and no posture head."""
  defaults = {
    "output_scale": torch.ones_like(model.output_scale),
    "posture_weight": torch.zeros_like(model.posture_weight),
    "posture_bias": torch.zeros_like(model.posture_bias),
  }
  return {**defaults, **state}
