"""Kinematic replay of clips in an mjlab env: write the pose each step, no physics.

Used to check that the online features (from simulator state) agree with the
offline ones (from the clip), that the predictor agrees with mocap, and to
price a clip's motion in a task's reward (`mjlab_psm.eval.balance`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import torch
from mjlab.entity import Entity

from mjlab_psm.features.offline import root_velocity
from mjlab_psm.motion.clip import Clip
from mjlab_psm.robots import RobotSpec

if TYPE_CHECKING:
  from mjlab.envs import ManagerBasedRlEnv


class ClipReplay:
  """Writes clip frames into the env's robots (root link and joints).

  With one clip, `write(t)` puts every env on frame t. With several, their
  frames are numbered one after the other (`first_frame(i)` is clip i's frame
  0), and `write(frames)` puts env n on `frames[n]`.
  """

  def __init__(
    self,
    env: ManagerBasedRlEnv,
    clips: Clip | Sequence[Clip],
    robot: RobotSpec,
    entity: str = "robot",
  ):
    clips = [clips] if isinstance(clips, Clip) else list(clips)
    self.env = env
    self.robot: Entity = env.scene[entity]
    self.joint_ids = self.robot.find_joints(robot.joint_names, preserve_order=True)[0]
    pose, vel, joint_pos, joint_vel = [], [], [], []
    for clip in clips:
      lin, ang = root_velocity(clip)
      pose.append(
        torch.cat(
          [torch.as_tensor(clip.root_pos), torch.as_tensor(clip.root_quat)], dim=-1
        )
      )
      vel.append(torch.cat([lin, ang], dim=-1))
      joints = torch.as_tensor(clip.joint_pos, dtype=torch.float64)
      joint_pos.append(joints)
      joint_vel.append(torch.gradient(joints, spacing=1.0 / clip.fps, dim=0)[0])
    dev, f32 = env.device, torch.float32
    self.pose = torch.cat(pose).to(dev, f32)
    self.vel = torch.cat(vel).to(dev, f32)
    self.joint_pos = torch.cat(joint_pos).to(dev, f32)
    self.joint_vel = torch.cat(joint_vel).to(dev, f32)
    sizes = torch.tensor([c.num_frames for c in clips])
    self._starts = torch.cumsum(sizes, 0) - sizes
    self.num_frames = int(sizes.sum())

  def first_frame(self, clip: int) -> int:
    """Index, in `write`'s numbering, of frame 0 of the `clip`-th clip."""
    return int(self._starts[clip])

  def write(self, t: int | torch.Tensor, joint_pos: torch.Tensor | None = None) -> None:
    """Set every env to frame t (an int, or one frame per env) and run forward
    kinematics, so derived quantities (sites, bodies) are current; optionally
    with other joint angles."""
    n = self.env.num_envs
    t = torch.as_tensor(t, device=self.env.device).expand(n)
    q = self.joint_pos[t] if joint_pos is None else joint_pos.expand(n, -1)
    full_q = self.robot.data.joint_pos.clone()
    full_v = torch.zeros_like(full_q)
    full_q[:, self.joint_ids] = q
    full_v[:, self.joint_ids] = self.joint_vel[t]
    self.robot.write_root_link_pose_to_sim(self.pose[t])
    self.robot.write_root_link_velocity_to_sim(self.vel[t])
    self.robot.write_joint_state_to_sim(full_q, full_v)
    self.env.scene.write_data_to_sim()
    self.env.sim.forward()
