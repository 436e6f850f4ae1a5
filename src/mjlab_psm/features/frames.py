"""Frame conventions shared by offline (clip) and online (simulator) features.

Quaternions are wxyz. The *yaw frame* is the root frame with roll and pitch
removed: x along the root's heading projected on the ground, z up.
"""

from __future__ import annotations

import torch
from mjlab.utils.lab_api.math import quat_apply, quat_apply_inverse, yaw_quat


def x_axis(quat: torch.Tensor) -> torch.Tensor:
  """World direction (..., 3) of the body's x axis.

  The unit vector is built on the quaternion's device, so a per-step call
  copies nothing from the host.
  """
  x = torch.zeros_like(quat[..., 1:])
  x[..., 0] = 1.0
  return quat_apply(quat, x)


def wrap_to_pi(angle: torch.Tensor) -> torch.Tensor:
  return torch.remainder(angle + torch.pi, 2 * torch.pi) - torch.pi


def yaw_frame_twist(
  root_quat: torch.Tensor, lin_vel_w: torch.Tensor, ang_vel_w: torch.Tensor
) -> torch.Tensor:
  """(vx, vy, wz): planar root velocity in the yaw frame and world-z angular rate."""
  v = quat_apply_inverse(yaw_quat(root_quat), lin_vel_w)
  return torch.stack([v[..., 0], v[..., 1], ang_vel_w[..., 2]], dim=-1)


def points_in_root_frame(
  root_pos: torch.Tensor, root_quat: torch.Tensor, points_w: torch.Tensor
) -> torch.Tensor:
  """World points (..., K, 3) expressed in the full root frame (..., K, 3)."""
  q = root_quat.unsqueeze(-2).expand(points_w.shape[:-1] + (4,))
  return quat_apply_inverse(q, points_w - root_pos.unsqueeze(-2))
