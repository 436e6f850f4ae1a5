"""The kinematic state every feature is computed from, as one named tuple."""

from __future__ import annotations

from typing import NamedTuple

import torch


class BodyPose(NamedTuple):
  """Joints, root and soles, batched over any leading axes (time offline, envs
  online): what the history, target and gait features read."""

  joint_pos: torch.Tensor
  """(..., J) joint angles (rad), robot-spec order."""
  root_pos: torch.Tensor
  """(..., 3) root position (m), world frame."""
  root_quat: torch.Tensor
  """(..., 4) root orientation, wxyz."""
  foot_pos_w: torch.Tensor
  """(..., 2, 3) (left, right) sole-site positions, world frame."""
  foot_quat_w: torch.Tensor
  """(..., 2, 4) (left, right) sole-site orientations, wxyz."""
