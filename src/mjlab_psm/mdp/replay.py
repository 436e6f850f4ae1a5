"""Kinematic replay of a clip in an mjlab env: write the pose each step, no physics.

Used to check that the online features (from simulator state) agree with the
offline ones (from the clip), and that the predictor agrees with mocap.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch
from mjlab.entity import Entity

from mjlab_psm.features.offline import root_velocity
from mjlab_psm.motion.clip import Clip
from mjlab_psm.robots import RobotSpec

if TYPE_CHECKING:
  from mjlab.envs import ManagerBasedRlEnv


class ClipReplay:
  """Writes frame t of `clip` into every env's robot (root link and joints)."""

  def __init__(
    self, env: ManagerBasedRlEnv, clip: Clip, robot: RobotSpec, entity: str = "robot"
  ):
    self.env = env
    self.robot: Entity = env.scene[entity]
    self.joint_ids = self.robot.find_joints(robot.joint_names, preserve_order=True)[0]
    dev, f32 = env.device, torch.float32
    lin, ang = root_velocity(clip)
    self.pose = torch.cat(
      [torch.as_tensor(clip.root_pos), torch.as_tensor(clip.root_quat)], dim=-1
    ).to(dev, f32)
    self.vel = torch.cat([lin, ang], dim=-1).to(dev, f32)
    joints = torch.as_tensor(clip.joint_pos, dtype=torch.float64)
    self.joint_pos = joints.to(dev, f32)
    self.joint_vel = torch.gradient(joints, spacing=1.0 / clip.fps, dim=0)[0].to(
      dev, f32
    )
    self.num_frames = clip.num_frames

  def write(self, t: int, joint_pos: torch.Tensor | None = None) -> None:
    """Set every env to frame t (optionally with other joint angles) and run
    forward kinematics, so derived quantities (sites, bodies) are current."""
    n = self.env.num_envs
    q = self.joint_pos[t] if joint_pos is None else joint_pos
    full_q = self.robot.data.joint_pos.clone()
    full_v = torch.zeros_like(full_q)
    full_q[:, self.joint_ids] = q.expand(n, -1)
    full_v[:, self.joint_ids] = self.joint_vel[t].expand(n, -1)
    self.robot.write_root_link_pose_to_sim(self.pose[t].expand(n, -1))
    self.robot.write_root_link_velocity_to_sim(self.vel[t].expand(n, -1))
    self.robot.write_joint_state_to_sim(full_q, full_v)
    self.env.scene.write_data_to_sim()
    self.env.sim.forward()
