"""Per-step history and target vectors from kinematic state: the one place both
the clip pipeline and the simulator-side state call, batched over any leading
axes (time offline, envs online)."""

from __future__ import annotations

import torch

from mjlab_psm.features.frames import points_in_root_frame
from mjlab_psm.features.gait import gait_descriptors
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.features.pose import BodyPose


def _columns(x: torch.Tensor, ids: tuple[int, ...]) -> list[torch.Tensor]:
  """`x[..., ids]` as views of its contiguous runs, to concatenate with the rest.

  Indexing with the list instead would copy it to the device on every call.
  """
  runs, start = [], 0
  for i in range(1, len(ids) + 1):
    if i == len(ids) or ids[i] != ids[i - 1] + 1:
      runs.append(x[..., ids[start] : ids[i - 1] + 1])
      start = i
  return runs


def history_step(
  layout: FeatureLayout, pose: BodyPose, twist: torch.Tensor
) -> torch.Tensor:
  """(..., 17): history joints, sole positions in the root frame, yaw-frame twist
  (`twist` is `yaw_frame_twist(...)`)."""
  feet = points_in_root_frame(pose.root_pos, pose.root_quat, pose.foot_pos_w)
  joints = _columns(pose.joint_pos, layout.history_joint_ids)
  return torch.cat([*joints, feet.flatten(-2), twist], dim=-1)


def target_step(
  layout: FeatureLayout, pose: BodyPose, duty: torch.Tensor
) -> torch.Tensor:
  """(..., 25): upper-body joint angles, then the 8 gait descriptors."""
  upper = _columns(pose.joint_pos, layout.upper_body_joint_ids)
  gait = gait_descriptors(pose, duty)
  return torch.cat([*upper, gait], dim=-1)
