"""Channel names and mirror tables of the three feature blocks, from a robot spec."""

from __future__ import annotations

from dataclasses import dataclass

from mjlab_psm.constants import FOOT_CHANNELS, GAIT_NAMES, TWIST_CHANNELS
from mjlab_psm.features.command import COMMAND_NAMES, LOOKAHEADS
from mjlab_psm.features.mirror import Mirror
from mjlab_psm.robots import RobotSpec

FEATURE_VERSION = "psm-features/1"
"""Bump whenever a definition below or in gait/command changes meaning."""


# Reflection in the sagittal (x-z) plane: y, and rotations about x and z, flip.
_FEET_MIRROR = Mirror((3, 4, 5, 0, 1, 2), (1.0, -1.0, 1.0, 1.0, -1.0, 1.0))
_TWIST_MIRROR = Mirror((0, 1, 2), (1.0, -1.0, -1.0))
_LOOKAHEAD_MIRROR = Mirror((0, 1, 2, 3, 4), (1.0, -1.0, 1.0, -1.0, -1.0))
_GAIT_MIRROR = Mirror.concat(
  Mirror.identity(2), Mirror.pairs(1, 1.0), Mirror.pairs(1, -1.0), Mirror.identity(2)
)


@dataclass(frozen=True)
class FeatureLayout:
  """History (per step), command and target channels for one robot."""

  history_names: tuple[str, ...]
  command_names: tuple[str, ...]
  target_names: tuple[str, ...]
  history_mirror: Mirror
  command_mirror: Mirror
  target_mirror: Mirror
  history_joint_ids: tuple[int, ...]
  """Indices of the history joints in the robot's joint order."""
  upper_body_joint_ids: tuple[int, ...]

  @property
  def num_upper(self) -> int:
    return len(self.upper_body_joint_ids)

  @staticmethod
  def from_robot(robot: RobotSpec) -> FeatureLayout:
    jm_hist = robot.joint_mirror(robot.history_joints)
    jm_up = robot.joint_mirror(robot.upper_body_joints)
    return FeatureLayout(
      history_names=robot.history_joints + FOOT_CHANNELS + TWIST_CHANNELS,
      command_names=COMMAND_NAMES,
      target_names=robot.upper_body_joints + GAIT_NAMES,
      history_mirror=Mirror.concat(
        Mirror(jm_hist.perm, jm_hist.sign), _FEET_MIRROR, _TWIST_MIRROR
      ),
      command_mirror=Mirror.concat(
        _TWIST_MIRROR, *([_LOOKAHEAD_MIRROR] * len(LOOKAHEADS))
      ),
      target_mirror=Mirror.concat(Mirror(jm_up.perm, jm_up.sign), _GAIT_MIRROR),
      history_joint_ids=tuple(robot.index(robot.history_joints)),
      upper_body_joint_ids=tuple(robot.index(robot.upper_body_joints)),
    )
