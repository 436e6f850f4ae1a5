"""PSM's matching rewards: exponential kernels against the frozen predictor.

Both read the forecast from the `StyleState` command term, so they hold no
state of their own and may sit at weight 0 (mjlab then skips them) without
freezing anything. Until a forecast from a full 25-step history exists after a
reset, and wherever a value is not finite, the reward is 0 (and counted).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch
from mjlab.managers.reward_manager import RewardTermCfg

from mjlab_psm.features.gait import GAIT_NAMES
from mjlab_psm.mdp.kernels import joint_sigmas, pose_kernel
from mjlab_psm.mdp.style_state import StyleState

if TYPE_CHECKING:
  from mjlab.envs import ManagerBasedRlEnv


def _masked(state: StyleState, reward: torch.Tensor) -> torch.Tensor:
  finite = torch.isfinite(reward)
  state.nonfinite_rewards += (~finite).sum()
  return torch.where(state.forecast_valid & finite, reward, 0.0)


class style_upper_body:
  """r_up = exp(-(1/J) sum_j (q_j - qhat_j)^2 / sigma_j^2) over the upper body.

  `sigma` maps joint-name patterns to radians (mjlab's regex-dict style) or is
  one float for all joints.
  """

  def __init__(self, cfg: RewardTermCfg, env: ManagerBasedRlEnv):
    state = env.command_manager.get_term(cfg.params["command_name"])
    assert isinstance(state, StyleState), "command_name must name a StyleState term"
    names = [state.layout.target_names[i] for i in range(state.layout.num_upper)]
    sigma = joint_sigmas(cfg.params["sigma"], names)
    self.sigma = torch.tensor(sigma, device=env.device)
    self.upper_ids = [state.joint_ids[i] for i in state.layout.upper_body_joint_ids]

  def __call__(
    self, env: ManagerBasedRlEnv, command_name: str, sigma: dict[str, float] | float
  ) -> torch.Tensor:
    del sigma
    state: StyleState = env.command_manager.get_term(command_name)
    q = state.robot.data.joint_pos[:, self.upper_ids]
    target = state.command[:, : state.layout.num_upper]
    return _masked(state, pose_kernel(q, target, self.sigma))


def style_gait(
  env: ManagerBasedRlEnv, command_name: str, descriptor: str, sigma: float
) -> torch.Tensor:
  """r_gait,i = exp(-(b_i - bhat_i)^2 / sigma_i^2) for one gait descriptor.

  b_i is measured from the simulator by the feature code used on clips.
  """
  if descriptor not in GAIT_NAMES:
    raise KeyError(f"unknown gait descriptor {descriptor!r}; known: {GAIT_NAMES}")
  state: StyleState = env.command_manager.get_term(command_name)
  i = state.layout.num_upper + GAIT_NAMES.index(descriptor)
  err = (state.measure_cached()[:, i] - state.command[:, i]) / sigma
  return _masked(state, torch.exp(-err.square()))
