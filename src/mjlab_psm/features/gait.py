"""Gait descriptors, measured the same way on clips and in the simulator.

All inputs are world-frame sole-site poses (`RobotSpec.foot_sites`), so mocap
and simulation decide contact by one kinematic rule (never a contact sensor,
which mocap does not have).

Descriptors per control step t (8 numbers, `GAIT_NAMES`):
- step_length (m): |(p_L - p_R) . h|, foot separation along the root heading h
  (horizontal unit vector of the root's x axis).
- step_width (m): |(p_L - p_R) . l|, separation along the lateral axis l = z x h.
- left/right_foot_pitch (rad): elevation of the foot's x axis below the
  horizon, toe down positive (0 when flat).
- left/right_foot_yaw (rad): foot heading minus root heading, wrapped to
  (-pi, pi]; positive turns the toe to the robot's left.
- root_height (m): root z above the ground plane z = 0 (flat ground).
- duty_cycle (fraction): share of the trailing `window` steps (t included)
  in double support, both feet in contact; fewer steps at a clip's start.
Contact: sole site below `height` (m) and moving slower than `speed` (m/s)
horizontally, speed by a backward difference at the control rate (0 at the
first step of a sequence, where no earlier step exists: the same online,
right after a reset, as offline, at a clip's first frame).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from mjlab_psm.features.frames import wrap_to_pi, x_axis
from mjlab_psm.features.pose import BodyPose


@dataclass(frozen=True)
class ContactRule:
  height: float = 0.04
  """Sole-site height (m) below which a foot may be in contact."""
  speed: float = 0.3
  """Horizontal sole speed (m/s) below which a low foot is in contact."""
  duty_window: int = 50
  """Trailing window (control steps, 1 s at 50 Hz) of the duty cycle."""


def foot_contact(
  foot_pos_w: torch.Tensor, fps: float, rule: ContactRule = ContactRule()
) -> torch.Tensor:
  """Contact flags (..., T, 2) from sole positions (..., T, 2, 3)."""
  step = foot_pos_w[..., 1:, :, :2] - foot_pos_w[..., :-1, :, :2]
  speed = torch.linalg.norm(step, dim=-1) * fps
  speed = torch.nn.functional.pad(speed, (0, 0, 1, 0))
  return (foot_pos_w[..., 2] < rule.height) & (speed < rule.speed)


def duty_cycle(contact: torch.Tensor, window: int) -> torch.Tensor:
  """Trailing double-support fraction (..., T) from contact flags (..., T, 2)."""
  double = (contact[..., 0] & contact[..., 1]).to(torch.float32)
  total = torch.cumsum(double, dim=-1)
  shifted = torch.nn.functional.pad(total, (window, 0))[..., : total.shape[-1]]
  count = torch.clamp(
    torch.arange(1, total.shape[-1] + 1, device=total.device), max=window
  )
  return (total - shifted) / count


def gait_descriptors(pose: BodyPose, duty: torch.Tensor) -> torch.Tensor:
  """Descriptors (..., 8) from the root and soles of `pose` and the duty (...,).

  Root and feet go through one batched x-axis rotation, and both separations
  through one product, so a simulator step issues few small ops.
  """
  root_pos, root_quat, foot_pos_w = pose.root_pos, pose.root_quat, pose.foot_pos_w
  x = x_axis(torch.cat([root_quat.unsqueeze(-2), pose.foot_quat_w], dim=-2))
  yaw = torch.atan2(x[..., 1], x[..., 0])  # (..., 3): root, left, right
  c, s = torch.cos(yaw[..., 0]), torch.sin(yaw[..., 0])
  axes = torch.stack([c, s, -s, c], dim=-1).unflatten(-1, (2, 2))  # h, l = z x h
  sep = foot_pos_w[..., 0, :2] - foot_pos_w[..., 1, :2]
  length_width = (sep.unsqueeze(-2) * axes).sum(-1).abs()
  feet_x = x[..., 1:, :]
  pitch = torch.atan2(-feet_x[..., 2], torch.linalg.norm(feet_x[..., :2], dim=-1))
  foot_yaw = wrap_to_pi(yaw[..., 1:] - yaw[..., :1])
  return torch.cat(
    [length_width, pitch, foot_yaw, root_pos[..., 2:], duty.unsqueeze(-1)], dim=-1
  )
