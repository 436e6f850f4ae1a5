"""Steering over a gait cycle: the yaw-rate reward a swaying, human gait needs.

mjlab's `track_angular_velocity` pays the instantaneous yaw rate, so the
pelvis's turn back and forth within each human step hides most of what
steering is worth, and a style-trained policy stops turning
(results/README.md, "Steering"). `add_psm_style` therefore adds
`track_turn_rate`, which pays the rate averaged over one gait cycle.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch
from mjlab.managers.reward_manager import RewardTermCfg
from mjlab.managers.scene_entity_config import SceneEntityCfg

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.features.offline import SMOOTH_WINDOW

if TYPE_CHECKING:
  from mjlab.envs import ManagerBasedRlEnv

_ROBOT = SceneEntityCfg("robot")
GAIT_CYCLE_S = SMOOTH_WINDOW / CONTROL_FPS
"""The window (s) of the clips' commands, their twist over one gait cycle."""


class track_turn_rate:
  """exp(-e^2 / std^2), e the commanded minus the root's yaw rate averaged over
  the trailing `window_s`: steering, paid apart from the sway within a cycle.

  The mean runs over the steps since the env's reset until the window is
  full. It counts only while called (weight != 0: mjlab skips a term at
  weight 0).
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


def turn_rate_term(command_name: str, std: float, weight: float) -> RewardTermCfg:
  """`track_turn_rate` of velocity command `command_name` over one gait cycle."""
  return RewardTermCfg(
    func=track_turn_rate,
    weight=weight,
    params={"command_name": command_name, "std": std, "window_s": GAIT_CYCLE_S},
  )
