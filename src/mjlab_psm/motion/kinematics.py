"""Forward kinematics of clips with mujoco on the robot's own (mjlab) model."""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from functools import cached_property

import mujoco
import numpy as np

from mjlab_psm.motion.clip import Clip
from mjlab_psm.robots import RobotSpec


def load_factory(path: str):
  """The function a spec's 'module:function' string names."""
  module, func = path.split(":")
  return getattr(importlib.import_module(module), func)


@dataclass(frozen=True)
class ClipKinematics:
  """World-frame poses of every body and of the foot sites, per frame (wxyz)."""

  body_names: tuple[str, ...]
  body_pos_w: np.ndarray
  """(T, B, 3)"""
  body_quat_w: np.ndarray
  """(T, B, 4)"""
  foot_pos_w: np.ndarray
  """(T, 2, 3) left, right sole sites."""
  foot_quat_w: np.ndarray
  """(T, 2, 4)"""


class RobotKinematics:
  """The robot's mujoco model, with joints addressed by the spec's names."""

  def __init__(self, robot: RobotSpec):
    self.robot = robot
    self.model: mujoco.MjModel = load_factory(robot.mjspec_factory)().compile()
    self.data = mujoco.MjData(self.model)
    self._qpos_adr = np.array(
      [self.model.joint(n).qposadr[0] for n in robot.joint_names], dtype=int
    )
    self._site_ids = [self.model.site(n).id for n in robot.foot_sites]

  @cached_property
  def joint_limits(self) -> np.ndarray:
    """(J, 2) joint ranges in radians, spec order."""
    return np.stack([self.model.joint(n).range for n in self.robot.joint_names])

  @cached_property
  def body_names(self) -> tuple[str, ...]:
    """All bodies but the world, in model order (mjlab's entity body order)."""
    return tuple(self.model.body(i).name for i in range(1, self.model.nbody))

  def forward(self, clip: Clip) -> ClipKinematics:
    m, d = self.model, self.data
    t = clip.num_frames
    nb = m.nbody - 1
    body_pos = np.empty((t, nb, 3))
    body_quat = np.empty((t, nb, 4))
    foot_pos = np.empty((t, 2, 3))
    foot_quat = np.empty((t, 2, 4))
    for i in range(t):
      d.qpos[:3] = clip.root_pos[i]
      d.qpos[3:7] = clip.root_quat[i]
      d.qpos[self._qpos_adr] = clip.joint_pos[i]
      mujoco.mj_kinematics(m, d)
      body_pos[i] = d.xpos[1:]
      body_quat[i] = d.xquat[1:]
      for k, sid in enumerate(self._site_ids):
        foot_pos[i, k] = d.site_xpos[sid]
        mujoco.mju_mat2Quat(foot_quat[i, k], d.site_xmat[sid])
    return ClipKinematics(self.body_names, body_pos, body_quat, foot_pos, foot_quat)
