"""PSM's per-env buffers, as named tensors that stay in place.

Every tensor a per-step writer changes is a field here, so the list a CUDA
graph restores after its warm-up (`tensors()`) follows from the fields.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import torch

from mjlab_psm.constants import GAIT_NAMES, HISTORY_LEN, HORIZON
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.features.touchdowns import StepState


class TensorFields:
  """A dataclass of tensors (a NamedTuple of tensors counts as its fields)."""

  def named_tensors(self) -> dict[str, torch.Tensor]:
    """Every tensor by field name ("field.part" inside a NamedTuple)."""
    out: dict[str, torch.Tensor] = {}
    for f in fields(self):  # type: ignore[arg-type]
      value = getattr(self, f.name)
      if isinstance(value, tuple):
        out |= {f"{f.name}.{k}": v for k, v in value._asdict().items()}
      else:
        out[f.name] = value
    return out

  def tensors(self) -> tuple[torch.Tensor, ...]:
    """Every tensor, in field order: what the writer of these buffers writes."""
    return tuple(self.named_tensors().values())


@dataclass
class StyleBuffers(TensorFields):
  """What the per-step update (`StyleState`) reads and writes."""

  history: torch.Tensor
  """(N, 25, H) lower-body history, oldest first."""
  contacts: torch.Tensor
  """(N, W, 2) bool contact window of the feet, oldest first."""
  prev_foot_pos: torch.Tensor
  """(N, 2, 3) world sole positions at the previous step (foot speed)."""
  steps: torch.Tensor
  """(N,) control steps recorded since the env's reset (the reset state counts)."""
  cues: torch.Tensor
  """(N, 18) command cues of the current step."""
  measured: torch.Tensor
  """(N, 25) target vector measured at the current step."""
  forecast: torch.Tensor
  """(N, 10, 25) the predictor's forecast from the current step."""
  forecast_valid: torch.Tensor
  """(N,) False until 25 steps of history exist after a reset, or if non-finite."""
  err_sum: torch.Tensor
  """(N, 9) the episode's online errors summed: upper-body RMSE, then each gait
  descriptor's absolute error against the last forecast."""
  err_steps: torch.Tensor
  """(N,) steps counted in `err_sum`."""
  nonfinite_count: torch.Tensor
  """() forecasts discarded because the predictor's input or output was NaN/inf."""
  step_state: StepState
  """Stride, period and age of the latest touchdown (`features.touchdowns`)."""

  @staticmethod
  def zeros(
    num_envs: int, layout: FeatureLayout, duty_window: int, device: str
  ) -> StyleBuffers:
    n, targets = num_envs, len(layout.target_names)

    def z(*shape: int, dtype: torch.dtype = torch.float32) -> torch.Tensor:
      return torch.zeros(shape, dtype=dtype, device=device)

    return StyleBuffers(
      history=z(n, HISTORY_LEN, len(layout.history_names)),
      contacts=z(n, duty_window, 2, dtype=torch.bool),
      prev_foot_pos=z(n, 2, 3),
      steps=z(n, dtype=torch.long),
      cues=z(n, len(layout.command_names)),
      measured=z(n, targets),
      forecast=z(n, HORIZON, targets),
      forecast_valid=z(n, dtype=torch.bool),
      err_sum=z(n, 1 + len(GAIT_NAMES)),
      err_steps=z(n),
      nonfinite_count=z(dtype=torch.long),
      step_state=StepState.zeros(n, device),
    )

  def forget(self, env_ids: torch.Tensor | slice) -> None:
    """Forget the episode of `env_ids` (a reset): no history, no forecast, no step."""
    self.history[env_ids] = 0.0
    self.contacts[env_ids] = False
    self.steps[env_ids] = 0
    self.forecast[env_ids] = 0.0
    self.forecast_valid[env_ids] = False
    for buf in self.step_state:
      buf[env_ids] = 0.0


@dataclass
class MatchBuffers(TensorFields):
  """What the gait match (`StyleState.gait_rewards`) writes once per env step."""

  gait_rewards: torch.Tensor
  """(N, 25) the kernel of each target column a `style_gait` term reads."""
  nonfinite_rewards: torch.Tensor
  """() style rewards zeroed because they were NaN/inf (counted by the rewards)."""

  @staticmethod
  def zeros(num_envs: int, layout: FeatureLayout, device: str) -> MatchBuffers:
    return MatchBuffers(
      gait_rewards=torch.zeros(num_envs, len(layout.target_names), device=device),
      nonfinite_rewards=torch.zeros((), dtype=torch.long, device=device),
    )
