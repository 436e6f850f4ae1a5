"""Locomotion terms mjlab 1.6 lacks."""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch
from mjlab.managers.scene_entity_config import SceneEntityCfg

if TYPE_CHECKING:
  from mjlab.envs import ManagerBasedRlEnv

_ROBOT = SceneEntityCfg("robot")


def root_height_l2(
  env: ManagerBasedRlEnv, target_height: float, asset_cfg: SceneEntityCfg = _ROBOT
) -> torch.Tensor:
  """Squared drift of the root height from a nominal one (flat ground, m^2)."""
  z = env.scene[asset_cfg.name].data.root_link_pos_w[:, 2]
  return torch.square(z - target_height)
