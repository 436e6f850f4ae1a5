"""Frame conventions shared by offline (clip) and online (simulator) features.

Quaternions are wxyz. The *yaw frame* is the root frame with roll and pitch
removed: x along the root's heading projected on the ground, z up.
"""

from __future__ import annotations

import torch
from mjlab.utils.lab_api.math import quat_apply, quat_apply_inverse, yaw_quat

_X = (1.0, 0.0, 0.0)


def heading(quat: torch.Tensor) -> torch.Tensor:
  """Yaw angle (rad) of the body's x axis in the world, (...,)."""
  x = quat_apply(
    quat, torch.tensor(_X, device=quat.device).expand(quat.shape[:-1] + (3,))
  )
  return torch.atan2(x[..., 1], x[..., 0])


def pitch_of_x_axis(quat: torch.Tensor) -> torch.Tensor:
  """Elevation of the body's x axis below the horizon (rad; toe down is positive)."""
  x = quat_apply(
    quat, torch.tensor(_X, device=quat.device).expand(quat.shape[:-1] + (3,))
  )
  return torch.atan2(-x[..., 2], torch.linalg.norm(x[..., :2], dim=-1))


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
