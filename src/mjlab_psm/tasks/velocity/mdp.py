"""Locomotion terms mjlab 1.6 lacks."""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch
from mjlab.managers.scene_entity_config import SceneEntityCfg

if TYPE_CHECKING:
  from mjlab.envs import ManagerBasedRlEnv
  from mjlab.managers.reward_manager import RewardTermCfg

_ROBOT = SceneEntityCfg("robot")


def root_height_l2(
  env: ManagerBasedRlEnv, target_height: float, asset_cfg: SceneEntityCfg = _ROBOT
) -> torch.Tensor:
  """Squared drift of the root height from a nominal one (flat ground, m^2)."""
  z = env.scene[asset_cfg.name].data.root_link_pos_w[:, 2]
  return torch.square(z - target_height)


class track_turn_rate:
  """exp(-e^2 / std^2), e the commanded minus the root's yaw rate averaged over
  the trailing `window_s`: steering, paid apart from the pelvis's turn back and
  forth within each gait cycle.

  mjlab's `track_angular_velocity` pays the instantaneous rate, so a human-like
  sway about the turn hides most of what steering is worth
  (results/README.md, "Steering"). The mean runs over the steps since the
  env's reset until the window is full. It counts only while called (weight
  != 0: mjlab skips a term at weight 0).
  """

  def __init__(self, cfg: RewardTermCfg, env: ManagerBasedRlEnv):
    std, window_s = cfg.params["std"], cfg.params["window_s"]
    if not std > 0:
      raise ValueError(f"track_turn_rate: std must be > 0 (rad/s), got {std}")
    self.window = round(window_s / env.step_dt)
    if self.window < 1:
      raise ValueError(f"track_turn_rate: window_s {window_s} is under one step")
    self.errors = torch.zeros(env.num_envs, self.window, device=env.device)
    """(N, window) ring of commanded minus measured yaw rates (rad/s)."""
    self.slot = 0
    self.filled = torch.zeros(env.num_envs, device=env.device)
    """Steps in the window since the env's reset (capped at its length)."""

  def reset(self, env_ids: torch.Tensor | slice | None = None) -> None:
    ids = slice(None) if env_ids is None else env_ids
    self.errors[ids] = 0.0
    self.filled[ids] = 0.0

  def __call__(
    self,
    env: ManagerBasedRlEnv,
    command_name: str,
    std: float,
    window_s: float,
    asset_cfg: SceneEntityCfg = _ROBOT,
  ) -> torch.Tensor:
    del window_s  # read when the term was built
    command = env.command_manager.get_command(command_name)
    assert command is not None, f"Command '{command_name}' not found."
    rate = env.scene[asset_cfg.name].data.root_link_ang_vel_b[:, 2]
    self.errors[:, self.slot] = command[:, 2] - rate
    self.slot = (self.slot + 1) % self.window
    self.filled.add_(1.0).clamp_(max=self.window)
    mean = self.errors.sum(1) / self.filled
    return torch.exp(-torch.square(mean) / std**2)
