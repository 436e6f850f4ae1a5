"""Features of a whole clip (batched over time) and its training windows."""

from __future__ import annotations

from dataclasses import dataclass

import torch
from mjlab.utils.lab_api.math import axis_angle_from_quat, quat_conjugate, quat_mul

from mjlab_psm.constants import HISTORY_LEN, HORIZON
from mjlab_psm.features.command import command_cues, future_twists, smooth_twist
from mjlab_psm.features.frames import yaw_frame_twist
from mjlab_psm.features.gait import ContactRule, duty_cycle, foot_contact
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.features.pose import BodyPose
from mjlab_psm.features.touchdowns import StepState, held_steps, travel_direction
from mjlab_psm.features.vectors import history_step, target_step
from mjlab_psm.motion.clip import Clip
from mjlab_psm.motion.kinematics import ClipKinematics

SMOOTH_WINDOW = 51
"""Command smoothing on clips (frames at 50 Hz, ~one gait cycle)."""


@dataclass(frozen=True)
class ClipFeatures:
  history: torch.Tensor
  """(T, 17) per-step history vector."""
  command: torch.Tensor
  """(T, 18) command block at each step."""
  target: torch.Tensor
  """(T, 25) per-step target vector."""
  contact: torch.Tensor
  """(T, 2) contact flags (left, right)."""


def root_velocity(clip: Clip) -> tuple[torch.Tensor, torch.Tensor]:
  """World linear and angular root velocity (T, 3) by central differences."""
  pos = torch.as_tensor(clip.root_pos, dtype=torch.float64)
  quat = torch.as_tensor(clip.root_quat, dtype=torch.float64)
  lin = torch.gradient(pos, spacing=1.0 / clip.fps, dim=0)[0]
  prev = torch.cat([quat[:1], quat[:-1]])
  nxt = torch.cat([quat[1:], quat[-1:]])
  span = torch.full((clip.num_frames, 1), 2.0, dtype=torch.float64)
  span[0] = span[-1] = 1.0
  ang = axis_angle_from_quat(quat_mul(nxt, quat_conjugate(prev))) * clip.fps / span
  return lin.float(), ang.float()


def root_twist(clip: Clip) -> torch.Tensor:
  """(T, 3) the root's twist (vx, vy, wz) in its own yaw frame."""
  lin, ang = root_velocity(clip)
  return yaw_frame_twist(torch.as_tensor(clip.root_quat, dtype=torch.float32), lin, ang)


def command_twist(clip: Clip) -> torch.Tensor:
  """(T, 3) the clip's twist as a velocity command: `root_twist` smoothed over
  a gait cycle, as the predictor's training commands are."""
  return smooth_twist(root_twist(clip), SMOOTH_WINDOW)


def clip_features(
  clip: Clip,
  kin: ClipKinematics,
  layout: FeatureLayout,
  rule: ContactRule | None = None,
) -> ClipFeatures:
  rule = rule or ContactRule()
  f32 = torch.float32
  pose = BodyPose(
    joint_pos=torch.as_tensor(clip.joint_pos, dtype=f32),
    root_pos=torch.as_tensor(clip.root_pos, dtype=f32),
    root_quat=torch.as_tensor(clip.root_quat, dtype=f32),
    foot_pos_w=torch.as_tensor(kin.foot_pos_w, dtype=f32),
    foot_quat_w=torch.as_tensor(kin.foot_quat_w, dtype=f32),
  )
  twist = root_twist(clip)
  contact = foot_contact(pose.foot_pos_w, clip.fps, rule)
  duty = duty_cycle(contact, rule.duty_window)
  dt = 1.0 / clip.fps
  command = command_cues(future_twists(smooth_twist(twist, SMOOTH_WINDOW)), dt)
  return ClipFeatures(
    history=history_step(layout, pose, twist),
    command=command,
    target=target_step(layout, pose, duty),
    contact=contact,
  )


def clip_steps(
  clip: Clip, kin: ClipKinematics, rule: ContactRule | None = None
) -> StepState:
  """The touchdown state after each frame of `clip` (`features.touchdowns`), the
  travel direction being its command twist's, as the style state's online."""
  foot_pos = torch.as_tensor(kin.foot_pos_w, dtype=torch.float32)
  return held_steps(
    foot_contact(foot_pos, clip.fps, rule or ContactRule()),
    torch.as_tensor(clip.root_quat, dtype=torch.float32),
    foot_pos,
    travel_direction(command_twist(clip)),
    clip.fps,
  )


def windows(
  feats: ClipFeatures, history_len: int = HISTORY_LEN, horizon: int = HORIZON
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
  """All (history, command, target) windows: history ends at t, targets t+1..t+H.

  Shapes (N, history_len, 17), (N, 18), (N, horizon, 25) with
  N = T - history_len - horizon + 1.
  """
  t_len = feats.history.shape[0]
  n = t_len - history_len - horizon + 1
  if n <= 0:
    empty = feats.history.new_zeros
    return (
      empty(0, history_len, feats.history.shape[1]),
      empty(0, feats.command.shape[1]),
      empty(0, horizon, feats.target.shape[1]),
    )
  hist = feats.history.unfold(0, history_len, 1)[:n].transpose(-1, -2)
  ends = torch.arange(history_len - 1, history_len - 1 + n)
  tgt = feats.target[history_len:].unfold(0, horizon, 1)[:n].transpose(-1, -2)
  return hist.contiguous(), feats.command[ends], tgt.contiguous()
